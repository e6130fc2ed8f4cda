//! `skillbus bench bus`: bus throughput and round trip against raw Zenoh, between two processes,
//! measured in the same run (`skillbus_bus::bench`); this file has the flags and the printing.

use anyhow::{Context, Result};
use clap::{Args, Subcommand};
use skillbus_bus::bench::{self, Harness, PeerKind};
use skillbus_sim::pinball::{Pinball, PinballConfig, PinballOptions};

use super::BusArgs;

#[derive(Debug, Subcommand)]
pub enum BenchCommand {
    /// Throughput of Transition messages and RemoteEnv round trip vs raw Zenoh (spawns a peer).
    Bus(BusBenchArgs),
    /// The peer side of `bench bus` (started by it).
    #[command(hide = true)]
    Peer(PeerArgs),
}

#[derive(Debug, Args)]
pub struct BusBenchArgs {
    /// Messages per throughput run.
    #[arg(long, default_value_t = 1_000_000)]
    pub messages: u64,
    /// Round trips per latency run.
    #[arg(long, default_value_t = 5_000)]
    pub round_trips: u64,
    /// Interleaved repetitions of every measurement; medians are reported.
    #[arg(long, default_value_t = 5)]
    pub rounds: usize,
}

#[derive(Debug, Args)]
pub struct PeerArgs {
    /// raw8, raw-equal, typed, raw-queryable or env (serves Pinball).
    #[arg(long)]
    pub kind: PeerKind,
    #[arg(long)]
    pub key: String,
    #[arg(long, default_value_t = 0)]
    pub count: u64,
}

pub fn run(bus_args: &BusArgs, cmd: BenchCommand) -> Result<()> {
    match cmd {
        BenchCommand::Bus(a) => bench_bus(a),
        BenchCommand::Peer(a) => {
            let bus = bus_args.open()?;
            let env = Pinball::new(PinballConfig::resolve("simple")?, PinballOptions::default());
            Ok(bench::peer(&bus, a.kind, &a.key, a.count, env)?)
        }
    }
}

fn bench_bus(a: BusBenchArgs) -> Result<()> {
    let exe = std::env::current_exe().context("locating the skillbus executable")?;
    let h = Harness::open(exe)?;
    let rounds = a.rounds.max(1);
    println!(
        "bus throughput: {} messages per run, {rounds} interleaved runs each, publisher and subscriber \
         in two processes (loopback TCP); medians",
        a.messages
    );
    for line in h.throughputs(a.messages, rounds)?.lines() {
        println!("{line}");
    }
    println!(
        "round trip: {} queries per run, {rounds} interleaved runs each; medians",
        a.round_trips
    );
    for line in h.round_trips(a.round_trips, rounds)?.lines() {
        println!("{line}");
    }
    Ok(())
}
