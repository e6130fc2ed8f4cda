//! `skillbus library bench`: the flags and the printing of the store benchmark
//! (`skillbus_library::bench`: a store in a child process, written to and queried from here).

use anyhow::{Context, Result};
use clap::Args;
use skillbus_library::bench::BenchStore;

#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Skills stored before the queries are measured.
    #[arg(long, default_value_t = 10_000)]
    pub skills: u64,
    /// Of those, how many are written one at a time (the rest with several in flight).
    #[arg(long, default_value_t = 1_000)]
    pub sequential: u64,
    /// Writes in flight during the concurrent phase.
    #[arg(long, default_value_t = 32)]
    pub concurrency: u64,
    /// `applicable` queries measured.
    #[arg(long, default_value_t = 2_000)]
    pub queries: u64,
    /// Database file (default: a fresh one in the temporary directory, removed afterwards).
    #[arg(long, value_name = "FILE")]
    pub db: Option<std::path::PathBuf>,
}

pub fn run(a: BenchArgs) -> Result<()> {
    let tmp = std::env::temp_dir().join(format!("skillbus-library-bench-{}", std::process::id()));
    let db = a.db.clone().unwrap_or_else(|| tmp.join("library.db"));
    let exe = std::env::current_exe().context("locating the skillbus executable")?;
    let store = BenchStore::start(&exe, &db)?;
    println!(
        "store in a child process, {} skills of {} bytes (16 Fourier features x 5 actions, 81-weight classifier)",
        a.skills,
        BenchStore::skill_bytes()?
    );
    let seq = a.sequential.min(a.skills);
    println!("{}", store.write_sequential(seq)?.line());
    if a.skills > seq {
        let rate = store.write_concurrent(seq, a.skills, a.concurrency)?;
        println!(
            "acknowledged writes, {} in flight: {rate:>8.0} /s",
            a.concurrency
        );
    }
    println!("{}", store.applicable(a.queries)?.line());
    store.close()?;
    if a.db.is_none() {
        let _ = std::fs::remove_dir_all(&tmp);
    }
    Ok(())
}
