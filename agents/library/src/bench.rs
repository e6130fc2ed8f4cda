//! The store benchmark of `skillbus library bench`: a store in a child process on a private
//! bus, written to and queried from this process; acknowledged writes per second (one at a
//! time and with several in flight) and the latency of `applicable` queries.

use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

use skillbus_bus::private::PrivateBus;
use skillbus_bus::{Bus, BusError, CodecError};

use crate::params::Filter;
use crate::service::{ClientError, LibraryClient};
use crate::synth::{SplitMix, pinball_spec, random_skill};

/// Why the benchmark stopped.
#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    #[error(transparent)]
    Bus(#[from] BusError),
    #[error(transparent)]
    Codec(#[from] CodecError),
    #[error(transparent)]
    Client(#[from] ClientError),
    #[error("starting the store")]
    Spawn(#[source] std::io::Error),
    #[error("the store did not come up within 30 s")]
    NotUp,
    #[error("a writer thread panicked")]
    WriterPanicked,
}

/// Latencies of one measured phase.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Latency {
    pub p50: Duration,
    pub p99: Duration,
}

/// The writes measured one at a time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sequential {
    pub per_second: f64,
    pub latency: Latency,
}

/// The `applicable` queries measured.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Applicability {
    /// The skills the stores evaluated (of the last query).
    pub candidates: u64,
    /// Skills accepting the state, on average over the queries.
    pub mean_accepted: f64,
    pub latency: Latency,
}

impl Latency {
    /// `p50 X ms  p99 Y ms`.
    pub fn text(&self) -> String {
        let ms = |d: Duration| format!("{:.2} ms", d.as_secs_f64() * 1e3);
        format!("p50 {}  p99 {}", ms(self.p50), ms(self.p99))
    }
}

impl Sequential {
    /// The report line of the writes one at a time.
    pub fn line(&self) -> String {
        format!(
            "acknowledged writes, 1 in flight:  {:>8.0} /s   latency {}",
            self.per_second,
            self.latency.text()
        )
    }
}

impl Applicability {
    /// The report line of the queries.
    pub fn line(&self) -> String {
        format!(
            "applicable over {} skills (best 10 returned, {:.0} accept on average): {}",
            self.candidates,
            self.mean_accepted,
            self.latency.text()
        )
    }
}

/// A store process on a private bus, and a client of it; the store is stopped (SIGTERM) and
/// reaped on drop.
#[derive(Debug)]
pub struct BenchStore {
    child: Child,
    bus: Bus,
    client: LibraryClient,
}

impl Drop for BenchStore {
    fn drop(&mut self) {
        let _ = nix::sys::signal::kill(
            nix::unistd::Pid::from_raw(self.child.id() as i32),
            nix::sys::signal::Signal::SIGTERM,
        );
        let _ = self.child.wait();
    }
}

impl BenchStore {
    /// Starts `program` (which must take the `skillbus` command line: bus flags, then `library
    /// serve …`) on database `db`, and waits until it answers; registers Pinball's spec.
    pub fn start(program: &Path, db: &Path) -> Result<BenchStore, BenchError> {
        let private = PrivateBus::open(&format!("library-bench-{}", std::process::id()))?;
        let bus = private.bus.clone();
        let child = Command::new(program)
            .args(private.child_flags())
            .args([
                "library",
                "serve",
                "--no-fetch-specs",
                "--sync-interval",
                "0",
                "--db",
            ])
            .arg(db)
            .env("RUST_LOG", "warn")
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .spawn()
            .map_err(BenchError::Spawn)?;
        let client = LibraryClient::new(&bus, Duration::from_secs(10));
        let store = BenchStore { child, bus, client };
        let deadline = Instant::now() + Duration::from_secs(30);
        while store.client.stats().map(|s| s.is_empty()).unwrap_or(true) {
            if Instant::now() > deadline {
                return Err(BenchError::NotUp);
            }
            std::thread::sleep(Duration::from_millis(50));
        }
        store.client.register_env("pinball", &pinball_spec())?;
        Ok(store)
    }

    /// The encoded size of a benchmark skill, in bytes.
    pub fn skill_bytes() -> Result<usize, BenchError> {
        Ok(skillbus_bus::codec::encode(&random_skill("x", 0))?.len())
    }

    /// Writes skills `0..n`, one acknowledged write at a time.
    pub fn write_sequential(&self, n: u64) -> Result<Sequential, BenchError> {
        let mut lat = Vec::with_capacity(n as usize);
        let start = Instant::now();
        for i in 0..n {
            let t = Instant::now();
            self.client.put(&random_skill(&format!("s{i:06}"), i))?;
            lat.push(t.elapsed());
        }
        let secs = start.elapsed().as_secs_f64();
        Ok(Sequential {
            per_second: n as f64 / secs.max(1e-9),
            latency: latency(&mut lat),
        })
    }

    /// Writes skills `from..to` with `in_flight` writers (the store commits them together);
    /// writes per second.
    pub fn write_concurrent(&self, from: u64, to: u64, in_flight: u64) -> Result<f64, BenchError> {
        let next = Arc::new(AtomicU64::new(from));
        let start = Instant::now();
        let workers: Vec<_> = (0..in_flight.max(1))
            .map(|_| {
                let (client, next) = (self.client.clone(), next.clone());
                std::thread::spawn(move || -> Result<(), ClientError> {
                    loop {
                        let i = next.fetch_add(1, Ordering::Relaxed);
                        if i >= to {
                            return Ok(());
                        }
                        client.put(&random_skill(&format!("s{i:06}"), i))?;
                    }
                })
            })
            .collect();
        for w in workers {
            w.join().map_err(|_| BenchError::WriterPanicked)??;
        }
        let secs = start.elapsed().as_secs_f64();
        Ok(to.saturating_sub(from) as f64 / secs.max(1e-9))
    }

    /// `queries` queries for the best 10 skills applicable at random Pinball states.
    pub fn applicable(&self, queries: u64) -> Result<Applicability, BenchError> {
        let mut rng = SplitMix(7);
        let mut lat = Vec::with_capacity(queries as usize);
        let mut found = 0usize;
        let mut candidates = 0;
        for _ in 0..queries {
            let state = [
                rng.unit(),
                rng.unit(),
                rng.unit() * 2.0 - 1.0,
                rng.unit() * 2.0 - 1.0,
            ];
            let t = Instant::now();
            let list = self
                .client
                .applicable("pinball", &state, &Filter::default(), 10)?;
            lat.push(t.elapsed());
            found += list.accepted as usize;
            candidates = list.candidates;
        }
        Ok(Applicability {
            candidates,
            mean_accepted: found as f64 / queries.max(1) as f64,
            latency: latency(&mut lat),
        })
    }

    /// Stops the store, then closes the bus.
    pub fn close(self) -> Result<(), BenchError> {
        let bus = self.bus.clone();
        drop(self);
        Ok(bus.close()?)
    }
}

fn latency(v: &mut [Duration]) -> Latency {
    Latency {
        p50: pct(v, 0.50),
        p99: pct(v, 0.99),
    }
}

/// The `q` quantile of `v` (nearest rank); zero when empty.
fn pct(v: &mut [Duration], q: f64) -> Duration {
    if v.is_empty() {
        return Duration::ZERO;
    }
    v.sort();
    let i = ((v.len() as f64 - 1.0) * q).round() as usize;
    v[i.min(v.len() - 1)]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_are_nearest_ranks() {
        let mut v: Vec<Duration> = (1..=101).map(Duration::from_millis).collect();
        v.reverse();
        assert_eq!(pct(&mut v, 0.5), Duration::from_millis(51));
        assert_eq!(pct(&mut v, 0.99), Duration::from_millis(100));
        assert_eq!(pct(&mut [], 0.5), Duration::ZERO);
    }
}
