//! `skillbus library …`: serve a skill library store on the bus, check a database file, and
//! benchmark a store from another process.

mod bench;

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

use anyhow::{Context, Result};
use clap::{Args, Subcommand};
use skillbus_library::service::{LibraryService, ServiceConfig};
use skillbus_library::{Reader, render};

use super::BusArgs;

#[derive(Debug, Subcommand)]
pub enum LibraryCommand {
    /// Serve the skill library stored in an SQLite file (created if missing).
    Serve(ServeArgs),
    /// Check a library database: SQLite integrity and the store's invariants.
    Check(CheckArgs),
    /// Measure acknowledged writes per second and `applicable` latency against a store in a
    /// child process.
    Bench(bench::BenchArgs),
}

#[derive(Debug, Args)]
pub struct ServeArgs {
    /// The SQLite database file.
    #[arg(long, value_name = "FILE")]
    pub db: PathBuf,
    /// Do not ask `sim/{env}/spec` for unknown environments (then only environments registered
    /// on `library/env/{env}` or learned from peer stores are accepted).
    #[arg(long)]
    pub no_fetch_specs: bool,
    /// Seconds between catch-up rounds with the other stores after the one at start (0: only
    /// at start).
    #[arg(long, default_value_t = 30.0)]
    pub sync_interval: f64,
    /// Seconds before a spec or catch-up query is given up.
    #[arg(long, default_value_t = 3.0)]
    pub timeout: f64,
}

#[derive(Debug, Args)]
pub struct CheckArgs {
    /// The SQLite database file.
    #[arg(long, value_name = "FILE")]
    pub db: PathBuf,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

pub fn run(bus: &BusArgs, cmd: LibraryCommand) -> Result<ExitCode> {
    match cmd {
        LibraryCommand::Serve(a) => serve(bus, a).map(|()| ExitCode::SUCCESS),
        LibraryCommand::Check(a) => check(a),
        LibraryCommand::Bench(a) => bench::run(a).map(|()| ExitCode::SUCCESS),
    }
}

fn serve(bus_args: &BusArgs, a: ServeArgs) -> Result<()> {
    let shutdown = crate::signal::shutdown_channel()?;
    let (bus, presence) = bus_args.open_as("library")?;
    presence.serves(format!("library {}", a.db.display()));
    let mut config = ServiceConfig::new(a.db.clone());
    config.fetch_specs = !a.no_fetch_specs;
    config.query_timeout = Duration::from_secs_f64(a.timeout);
    config.sync_interval =
        (a.sync_interval > 0.0).then(|| Duration::from_secs_f64(a.sync_interval));
    let service = LibraryService::start(&bus, config)
        .with_context(|| format!("starting the skill library on {}", a.db.display()))?;
    let st = service.stats()?;
    tracing::info!(
        "library serving {} as store {}: {} skills ({} retired), {} versions, {} envs",
        a.db.display(),
        service.store_id(),
        st.skills,
        st.retired,
        st.versions,
        st.envs
    );
    let _ = shutdown.recv();
    let st = service.stats()?;
    let refused: u64 = st.rejected.iter().map(|(_, n)| n).sum();
    tracing::info!(
        versions = st.versions,
        refused,
        duplicates = st.duplicates,
        "library shutting down"
    );
    service.shutdown();
    bus.close()?;
    Ok(())
}

fn check(a: CheckArgs) -> Result<ExitCode> {
    let reader = Reader::open(&a.db).with_context(|| format!("opening {}", a.db.display()))?;
    let problems = reader.integrity_check()?;
    let st = reader.stats()?;
    let ok = problems == ["ok"];
    if a.json {
        println!("{}", render::check_json(&a.db, &problems, &st));
    } else {
        print!("{}", render::check(&a.db, &problems, &st));
    }
    Ok(if ok {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}
