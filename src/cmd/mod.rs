//! Command-line interface: parse, then call into a crate. One file per subcommand.

mod abstraction;
mod agent;
mod bench;
mod bus_args;
mod chaining_args;
mod compare;
mod cst;
mod dash;
mod demo;
mod experiment;
mod library;
mod merge;
mod playroom_agent;
mod playroom_args;
mod ps;
mod record;
mod report;
mod router;
mod schema;
mod serve;
mod sim;
mod skills;
mod up;

use std::process::ExitCode;

use anyhow::Result;
use clap::{Parser, Subcommand};

pub use bus_args::BusArgs;

/// skillbus: autonomous robot skill acquisition over Zenoh.
#[derive(Debug, Parser)]
#[command(name = "skillbus", version, about, propagate_version = true)]
pub struct Cli {
    #[command(flatten)]
    pub bus: BusArgs,
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Serve a simulator on the bus.
    #[command(subcommand)]
    Sim(sim::SimCommand),
    /// Run an agent against an environment on the bus.
    #[command(subcommand)]
    Agent(agent::AgentCommand),
    /// List the live skillbus processes on the bus.
    Ps(ps::PsArgs),
    /// Start the processes of a manifest and supervise them.
    Up(up::UpArgs),
    /// Benchmarks of the bus.
    #[command(subcommand)]
    Bench(bench::BenchCommand),
    /// Serve an algorithm on the bus (abstraction selection, CST).
    #[command(subcommand)]
    Serve(serve::ServeCommand),
    /// Ask the abstraction-selection service; write Playroom sample trajectories.
    #[command(subcommand)]
    Abstraction(abstraction::AbstractionCommand),
    /// CST in process: segment trajectory files into a skill tree.
    #[command(subcommand)]
    Cst(cst::CstCommand),
    /// Run or inspect a skill library store (SQLite).
    #[command(subcommand)]
    Library(library::LibraryCommand),
    /// Browse, query, export and import the skill library over the bus.
    Skills(skills::SkillsArgs),
    /// Reproduce the seed's experiments in process (CSV + figures).
    #[command(subcommand)]
    Experiment(experiment::ExperimentCommand),
    /// Demonstration trajectories from a planner (CBOR, CSV and figures).
    #[command(subcommand)]
    Demo(demo::DemoCommand),
    /// Render the learning curves of every experiment result in a folder (PNG and SVG).
    Report(report::ReportArgs),
    /// A Zenoh router: sites connect through routers, client-mode processes (`--mode client`)
    /// through one.
    Router(router::RouterArgs),
    /// The live dashboard of the namespace: a web page of its processes, learning curves,
    /// worlds, skills and service answers.
    Dash(dash::DashArgs),
    /// Record the bus into an MCAP file (one channel per key, payloads as they travelled).
    Record(record::RecordArgs),
    /// Publish a recording again: its timing scaled by --rate, or --max (as fast as possible,
    /// lossless).
    Replay(record::ReplayArgs),
    /// What an MCAP recording holds: duration, messages per channel and schema, compression.
    Info(record::InfoArgs),
    /// The JSON Schema of each bus message (the shape of its CBOR payload), for clients in
    /// other languages.
    Schema(schema::SchemaArgs),
    /// Welch tests, window by window, between two conditions' per-episode CSVs (and paired
    /// t-tests when their runs share seeds).
    Compare(compare::CompareArgs),
    /// Combine an experiment's shards (`experiment … --shard I/N`) into the files of one run.
    Merge(merge::MergeArgs),
}

/// Runs the parsed command line.
pub fn run(cli: Cli) -> Result<ExitCode> {
    match cli.command {
        Command::Sim(c) => sim::run(&cli.bus, c).map(|()| ExitCode::SUCCESS),
        Command::Agent(c) => agent::run(&cli.bus, c).map(|()| ExitCode::SUCCESS),
        Command::Experiment(c) => experiment::run(c).map(|()| ExitCode::SUCCESS),
        Command::Ps(a) => ps::run(&cli.bus, a).map(|()| ExitCode::SUCCESS),
        Command::Up(a) => up::run(&cli.bus, a),
        Command::Bench(c) => bench::run(&cli.bus, c).map(|()| ExitCode::SUCCESS),
        Command::Serve(c) => serve::run(&cli.bus, c).map(|()| ExitCode::SUCCESS),
        Command::Abstraction(c) => abstraction::run(&cli.bus, c).map(|()| ExitCode::SUCCESS),
        Command::Cst(c) => cst::run(&cli.bus, c).map(|()| ExitCode::SUCCESS),
        Command::Library(c) => library::run(&cli.bus, c),
        Command::Skills(c) => skills::run(&cli.bus, c),
        Command::Report(a) => report::run(a),
        Command::Router(a) => router::run(&cli.bus, a).map(|()| ExitCode::SUCCESS),
        Command::Dash(a) => dash::run(&cli.bus, a).map(|()| ExitCode::SUCCESS),
        Command::Record(a) => record::record(&cli.bus, a).map(|()| ExitCode::SUCCESS),
        Command::Replay(a) => record::replay_file(&cli.bus, a).map(|()| ExitCode::SUCCESS),
        Command::Info(a) => record::info(a).map(|()| ExitCode::SUCCESS),
        Command::Schema(a) => schema::run(a).map(|()| ExitCode::SUCCESS),
        Command::Compare(a) => compare::run(a).map(|()| ExitCode::SUCCESS),
        Command::Merge(a) => merge::run(a).map(|()| ExitCode::SUCCESS),
        Command::Demo(c) => demo::run(c).map(|()| ExitCode::SUCCESS),
    }
}
