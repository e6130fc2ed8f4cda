//! `skillbus record`, `replay` and `info`: the bus into MCAP files and back, and what a file
//! holds (`skillbus_record`).

use std::path::PathBuf;
use std::time::Duration;

use anyhow::{Context, Result};
use clap::Args;
use skillbus_record::{Info, RecordConfig, Recorder, ReplayConfig, ViewConfig, replay};

use super::BusArgs;

#[derive(Debug, Args)]
pub struct RecordArgs {
    /// Key expressions relative to the namespace (e.g. `sim/*/transitions`); default: all.
    pub keys: Vec<String>,
    /// The file to write.
    #[arg(short, long, default_value = "skillbus.mcap")]
    pub output: PathBuf,
    /// Keys (relative) to leave out.
    #[arg(long)]
    pub exclude: Vec<String>,
    /// Stop after this many seconds (default: at Ctrl-C).
    #[arg(long)]
    pub duration: Option<f64>,
    /// Start a new file (NAME-1.mcap, NAME-2.mcap, …) when one reaches this many MB.
    #[arg(long, value_name = "MB")]
    pub split_size: Option<f64>,
    /// Scenes per second of each environment on the Foxglove channels (0: one per transition).
    #[arg(long, default_value_t = 30.0)]
    pub scene_hz: f64,
    /// Raw channels only: no Foxglove channels (scenes, episode statistics, log).
    #[arg(long)]
    pub no_views: bool,
}

#[derive(Debug, Args)]
pub struct InfoArgs {
    /// MCAP recordings.
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// As JSON.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Args)]
pub struct ReplayArgs {
    /// An MCAP recording (of `skillbus record`); the files of a split one, in order.
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// Play the recorded timing this many times faster.
    #[arg(long, default_value_t = 1.0, conflicts_with = "max")]
    pub rate: f64,
    /// As fast as possible, and still lossless (congestion control Block).
    #[arg(long)]
    pub max: bool,
    /// Play it again and again (until Ctrl-C).
    #[arg(long = "loop")]
    pub repeat: bool,
    /// Seconds after the first message to start at.
    #[arg(long)]
    pub start: Option<f64>,
    /// Seconds after the first message to end at.
    #[arg(long)]
    pub end: Option<f64>,
    /// Only these topics (key expressions relative to the namespace); default: all. The
    /// messages go to the bus's namespace (`--namespace`), whichever one was recorded.
    #[arg(long)]
    pub keys: Vec<String>,
}

pub fn record(bus_args: &BusArgs, a: RecordArgs) -> Result<()> {
    if !(a.scene_hz >= 0.0 && a.scene_hz.is_finite()) {
        anyhow::bail!("--scene-hz {} must be a finite number ≥ 0", a.scene_hz);
    }
    let split_bytes = match a.split_size {
        Some(mb) if mb > 0.0 && mb.is_finite() => Some((mb * 1e6) as u64),
        Some(mb) => anyhow::bail!("--split-size {mb} must be a positive number of MB"),
        None => None,
    };
    let views = (!a.no_views).then(|| ViewConfig {
        scene_interval_ns: if a.scene_hz > 0.0 {
            (1e9 / a.scene_hz) as u64
        } else {
            0
        },
    });
    let shutdown = crate::signal::shutdown_channel()?;
    let (bus, presence) = bus_args.open_as("record")?;
    presence.serves(format!("recording {}", a.output.display()));
    let recorder = Recorder::start(
        &bus,
        RecordConfig {
            keys: a.keys,
            exclude: a.exclude,
            path: a.output.clone(),
            views,
            split_bytes,
        },
    )?;
    tracing::info!("recording into {}", a.output.display());
    match a.duration {
        Some(s) => {
            let d = Duration::try_from_secs_f64(s)
                .with_context(|| format!("--duration {s} is not a duration"))?;
            let _ = shutdown.recv_timeout(d);
        }
        None => {
            let _ = shutdown.recv();
        }
    }
    let stats = recorder.stop()?;
    let files: Vec<String> = stats
        .files
        .iter()
        .map(|f| f.display().to_string())
        .collect();
    println!(
        "recorded {} messages, {} joins/leaves and {} derived messages into {}",
        stats.messages,
        stats.liveliness,
        stats.derived,
        files.join(", ")
    );
    Ok(())
}

pub fn info(a: InfoArgs) -> Result<()> {
    for (k, file) in a.files.iter().enumerate() {
        let info = Info::read(file)?;
        if a.json {
            println!("{}", serde_json::to_string_pretty(&info)?);
        } else {
            print!("{}{}", if k > 0 { "\n" } else { "" }, info.render());
        }
    }
    Ok(())
}

pub fn replay_file(bus_args: &BusArgs, a: ReplayArgs) -> Result<()> {
    let (bus, _presence) = bus_args.open_as("replay")?;
    // Let the session meet its peers before the first put.
    bus.settle(Duration::from_secs(1));
    let config = ReplayConfig {
        rate: (!a.max).then_some(a.rate),
        start: a.start,
        end: a.end,
        keys: a.keys,
        passes: if a.repeat { u32::MAX } else { 1 },
    };
    let stats = replay(&bus, &a.files, &config)?;
    let files: Vec<String> = a.files.iter().map(|f| f.display().to_string()).collect();
    println!(
        "replayed {} messages from {} ({} left out)",
        stats.messages,
        files.join(", "),
        stats.skipped
    );
    Ok(())
}
