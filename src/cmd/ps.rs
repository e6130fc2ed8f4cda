//! `skillbus ps`: the live processes on the bus, from liveliness.

use std::time::Duration;

use anyhow::Result;
use clap::Args;
use skillbus_bus::ps;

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
            println!("{}", ps::json(p));
        }
    } else {
        print!("{}", ps::table(&procs));
    }
    bus.close()?;
    Ok(())
}
