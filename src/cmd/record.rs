//! `skillbus record` and `skillbus info`: the bus into an MCAP file, and what a file holds
//! (`skillbus_record`).

use std::path::PathBuf;
use std::time::Duration;

use anyhow::{Context, Result};
use clap::Args;
use skillbus_record::{Info, RecordConfig, Recorder, ReplayConfig, replay};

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
}

#[derive(Debug, Args)]
pub struct InfoArgs {
    /// An MCAP recording.
    pub file: PathBuf,
    /// As JSON.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Args)]
pub struct ReplayArgs {
    /// An MCAP recording (of `skillbus record`).
    pub file: PathBuf,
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
    let shutdown = crate::signal::shutdown_channel()?;
    let (bus, _presence) = bus_args.open_as("record")?;
    let recorder = Recorder::start(
        &bus,
        RecordConfig {
            keys: a.keys,
            exclude: a.exclude,
            path: a.output.clone(),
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
    let (stats, _) = recorder.stop()?;
    println!(
        "recorded {} messages and {} joins/leaves into {}",
        stats.messages,
        stats.liveliness,
        a.output.display()
    );
    Ok(())
}

pub fn info(a: InfoArgs) -> Result<()> {
    let info = Info::read(&a.file)?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&info)?);
    } else {
        print!("{}", info.render());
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
    let stats = replay(&bus, &a.file, &config)?;
    println!(
        "replayed {} messages from {} ({} left out)",
        stats.messages,
        a.file.display(),
        stats.skipped
    );
    Ok(())
}
