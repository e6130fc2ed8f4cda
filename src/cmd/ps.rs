//! `skillbus ps`: the live processes on the bus, from liveliness.

use std::time::Duration;

use anyhow::Result;
use clap::Args;
use skillbus_bus::presence::now_ms;

use super::BusArgs;

#[derive(Debug, Args)]
pub struct PsArgs {
    /// Seconds to wait for answers.
    #[arg(long, default_value_t = 1.0)]
    pub timeout: f64,
    /// Print JSON lines instead of a table.
    #[arg(long)]
    pub json: bool,
}

pub fn run(bus_args: &BusArgs, a: PsArgs) -> Result<()> {
    let bus = bus_args.open()?;
    let timeout = Duration::from_secs_f64(a.timeout);
    // A fresh session learns the other peers by gossip: let that finish before asking.
    bus.settle(timeout);
    let procs = bus.processes(timeout)?;
    if a.json {
        for p in &procs {
            let info = p.info.as_ref();
            println!(
                "{}",
                serde_json::json!({
                    "role": p.role,
                    "instance": p.instance,
                    "host": info.map(|i| i.host.clone()),
                    "pid": info.map(|i| i.pid),
                    "uptime_s": info.map(|i| now_ms().saturating_sub(i.started_ms) / 1000),
                    "version": info.map(|i| i.version.clone()),
                })
            );
        }
    } else {
        println!(
            "{:<10} {:<28} {:<20} {:>8} {:>10}  VERSION",
            "ROLE", "INSTANCE", "HOST", "PID", "UPTIME"
        );
        for p in &procs {
            match &p.info {
                Some(i) => println!(
                    "{:<10} {:<28} {:<20} {:>8} {:>10}  {}",
                    p.role,
                    p.instance,
                    i.host,
                    i.pid,
                    uptime(now_ms().saturating_sub(i.started_ms)),
                    i.version
                ),
                None => println!(
                    "{:<10} {:<28} {:<20} {:>8} {:>10}  -",
                    p.role, p.instance, "?", "?", "?"
                ),
            }
        }
    }
    bus.close()?;
    Ok(())
}

fn uptime(ms: u64) -> String {
    let s = ms / 1000;
    match s {
        0..60 => format!("{s}s"),
        60..3600 => format!("{}m{:02}s", s / 60, s % 60),
        _ => format!("{}h{:02}m", s / 3600, (s % 3600) / 60),
    }
}
