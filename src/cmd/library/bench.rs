//! `skillbus library bench`: a store in a child process on a private bus, written to and
//! queried from this process. Reports acknowledged writes per second (one at a time and with
//! several in flight) and the latency of `applicable` queries over the stored population.

use std::process::{Child, Command, Stdio};
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

use anyhow::{Context, Result, bail};
use clap::Args;
use skillbus_bus::{Bus, BusConfig, Name};
use skillbus_library::params::Filter;
use skillbus_library::service::LibraryClient;
use skillbus_library::synth::{SplitMix, pinball_spec, random_skill};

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

/// The store child; killed and reaped on drop.
struct StoreChild(Child);

impl Drop for StoreChild {
    fn drop(&mut self) {
        let _ = nix::sys::signal::kill(
            nix::unistd::Pid::from_raw(self.0.id() as i32),
            nix::sys::signal::Signal::SIGTERM,
        );
        let _ = self.0.wait();
    }
}

pub fn run(a: BenchArgs) -> Result<()> {
    let ns = format!("library-bench-{}", std::process::id());
    let tmp = std::env::temp_dir().join(format!("skillbus-library-bench-{}", std::process::id()));
    let db = a.db.clone().unwrap_or_else(|| tmp.join("library.db"));
    let bus = Bus::open(&BusConfig {
        namespace: Name::new("namespace", ns.clone())?,
        listen: vec!["tcp/127.0.0.1:0".to_owned()],
        ..BusConfig::default()
    })?;
    let locator = bus
        .locators()
        .into_iter()
        .next()
        .context("the bench session has no locator")?;
    let child = Command::new(std::env::current_exe()?)
        .args([
            "--namespace",
            &ns,
            "--connect",
            &locator,
            "--listen",
            "tcp/127.0.0.1:0",
        ])
        .args([
            "library",
            "serve",
            "--no-fetch-specs",
            "--sync-interval",
            "0",
            "--db",
        ])
        .arg(&db)
        .env("RUST_LOG", "warn")
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .spawn()
        .context("starting the store")?;
    let _child = StoreChild(child);
    let client = LibraryClient::new(&bus, Duration::from_secs(10));
    let deadline = Instant::now() + Duration::from_secs(30);
    while client.stats().map(|s| s.is_empty()).unwrap_or(true) {
        if Instant::now() > deadline {
            bail!("the store did not come up within 30 s");
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    client.register_env("pinball", &pinball_spec())?;
    let size = skillbus_bus::codec::encode(&random_skill("x", 0))?.len();
    println!(
        "store in a child process, {} skills of {size} bytes (16 Fourier features x 5 actions, 81-weight classifier)",
        a.skills
    );

    // One acknowledged write at a time.
    let seq = a.sequential.min(a.skills);
    let mut lat = Vec::with_capacity(seq as usize);
    let start = Instant::now();
    for i in 0..seq {
        let t = Instant::now();
        client.put(&random_skill(&format!("s{i:06}"), i))?;
        lat.push(t.elapsed());
    }
    let secs = start.elapsed().as_secs_f64();
    println!(
        "acknowledged writes, 1 in flight:  {:>8.0} /s   latency p50 {}  p99 {}",
        seq as f64 / secs.max(1e-9),
        ms(pct(&mut lat, 0.50)),
        ms(pct(&mut lat, 0.99))
    );

    // The rest with several in flight (the store commits them together).
    let rest = a.skills - seq;
    if rest > 0 {
        let next = Arc::new(AtomicU64::new(seq));
        let start = Instant::now();
        let workers: Vec<_> = (0..a.concurrency.max(1))
            .map(|_| {
                let (client, next, total) = (client.clone(), next.clone(), a.skills);
                std::thread::spawn(move || -> Result<()> {
                    loop {
                        let i = next.fetch_add(1, Ordering::Relaxed);
                        if i >= total {
                            return Ok(());
                        }
                        client.put(&random_skill(&format!("s{i:06}"), i))?;
                    }
                })
            })
            .collect();
        for w in workers {
            w.join()
                .map_err(|_| anyhow::anyhow!("a writer thread panicked"))??;
        }
        let secs = start.elapsed().as_secs_f64();
        println!(
            "acknowledged writes, {} in flight: {:>8.0} /s",
            a.concurrency,
            rest as f64 / secs.max(1e-9)
        );
    }

    // Applicability at random states.
    let mut rng = SplitMix(7);
    let mut lat = Vec::with_capacity(a.queries as usize);
    let mut found = 0usize;
    let mut candidates = 0;
    for _ in 0..a.queries {
        let state = [
            rng.unit(),
            rng.unit(),
            rng.unit() * 2.0 - 1.0,
            rng.unit() * 2.0 - 1.0,
        ];
        let t = Instant::now();
        let list = client.applicable("pinball", &state, &Filter::default(), 10)?;
        lat.push(t.elapsed());
        found += list.accepted as usize;
        candidates = list.candidates;
    }
    println!(
        "applicable over {candidates} skills (best 10 returned, {:.0} accept on average): p50 {}  p99 {}",
        found as f64 / a.queries.max(1) as f64,
        ms(pct(&mut lat, 0.50)),
        ms(pct(&mut lat, 0.99))
    );
    drop(_child);
    bus.close()?;
    if a.db.is_none() {
        let _ = std::fs::remove_dir_all(&tmp);
    }
    Ok(())
}

fn pct(v: &mut [Duration], q: f64) -> Duration {
    if v.is_empty() {
        return Duration::ZERO;
    }
    v.sort();
    let i = ((v.len() as f64 - 1.0) * q).round() as usize;
    v[i.min(v.len() - 1)]
}

fn ms(d: Duration) -> String {
    format!("{:.2} ms", d.as_secs_f64() * 1e3)
}
