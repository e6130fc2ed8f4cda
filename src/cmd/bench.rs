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
    /// Slots of the vector environment (Pinball) stepped per batch.
    #[arg(long, default_value_t = 256)]
    pub envs: usize,
    /// Batches per vector run.
    #[arg(long, default_value_t = 2_000)]
    pub batches: u64,
}

#[derive(Debug, Args)]
pub struct PeerArgs {
    /// raw8, raw-equal, typed, raw-queryable, raw-echo, tcp-echo, env (serves Pinball) or
    /// vec-env (serves `count` Pinballs).
    #[arg(long)]
    pub kind: PeerKind,
    #[arg(long)]
    pub key: String,
    #[arg(long, default_value_t = 0)]
    pub count: u64,
}

pub fn run(bus_args: &BusArgs, cmd: BenchCommand) -> Result<()> {
    match cmd {
        BenchCommand::Bus(a) => bench_bus(a, bus_args.zenoh_config.clone()),
        BenchCommand::Peer(a) => {
            let bus = bus_args.open()?;
            Ok(bench::peer(&bus, a.kind, &a.key, a.count, pinball()?)?)
        }
    }
}

fn bench_bus(a: BusBenchArgs, zenoh_config: Option<std::path::PathBuf>) -> Result<()> {
    let exe = std::env::current_exe().context("locating the skillbus executable")?;
    if let Some(file) = &zenoh_config {
        println!(
            "both processes use the Zenoh configuration {}",
            file.display()
        );
    }
    let h = Harness::open(exe, zenoh_config)?;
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
    println!(
        "vector environment: {} batches of {} Pinball slots per run, {rounds} interleaved runs; medians",
        a.batches, a.envs
    );
    for line in h
        .vector_rates(a.envs.max(1), a.batches, rounds, pinball()?)?
        .lines()
    {
        println!("{line}");
    }
    Ok(())
}

/// The benchmarks' Pinball, the simple table, slot k seeded with k.
fn pinball() -> Result<impl Fn(u64) -> Pinball> {
    let table = PinballConfig::resolve("simple")?;
    Ok(move |seed| {
        let options = PinballOptions {
            seed,
            ..PinballOptions::default()
        };
        Pinball::new(table.clone(), options)
    })
}
