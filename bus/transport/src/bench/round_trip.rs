//! Round trips: a peer serves, this process queries it one request at a time.

use std::time::{Duration, Instant};

use zenoh::Wait;

use super::{BenchError, Harness, PeerKind, median, zenoh};
use crate::env::RemoteEnv;
use crate::msg::Action;
use crate::{Env, Name};

/// Medians, in µs, of the per-run median round trip, over interleaved runs.
#[derive(Debug, Clone, PartialEq)]
pub struct RoundTrips {
    /// A raw Zenoh query answered with 8 bytes.
    pub raw_us: f64,
    /// A `RemoteEnv` step of the peer's environment.
    pub env_us: f64,
}

impl RoundTrips {
    /// The report: a line per kind, the `RemoteEnv` step against the raw query.
    pub fn lines(&self) -> Vec<String> {
        let (raw, env) = (self.raw_us, self.env_us);
        vec![
            format!("  raw zenoh query (8-byte reply)   {raw:>7.1} µs"),
            format!(
                "  RemoteEnv step (Pinball)         {env:>7.1} µs  = {:.2}× raw",
                env / raw
            ),
        ]
    }
}

impl Harness {
    /// `rounds` interleaved runs of `n` round trips of each kind.
    pub fn round_trips(&self, n: u64, rounds: usize) -> Result<RoundTrips, BenchError> {
        let (mut raw, mut env) = (Vec::new(), Vec::new());
        for _ in 0..rounds.max(1) {
            raw.push(self.round_trip(PeerKind::RawQueryable, n)?);
            env.push(self.round_trip(PeerKind::Env, n)?);
        }
        Ok(RoundTrips {
            raw_us: median(raw),
            env_us: median(env),
        })
    }

    /// Starts a serving peer and measures `n` round trips: the median, in µs.
    fn round_trip(&self, kind: PeerKind, n: u64) -> Result<f64, BenchError> {
        let key = self.key(kind);
        let mut child = self.spawn(kind, &key, 0)?;
        let mut samples = Vec::with_capacity(n as usize);
        let warmup = (n / 10).max(100);
        if kind == PeerKind::Env {
            let name = Name::new("env", "bench")?;
            let mut env = RemoteEnv::connect(
                &self.private.bus,
                &name,
                Duration::from_secs(20),
                Duration::from_secs(5),
            )?;
            env.reset(Some(1))?;
            for i in 0..n + warmup {
                let start = Instant::now();
                let tr = env.step(&Action::Discrete((i % 5) as u32))?;
                let dt = start.elapsed();
                if tr.done() {
                    env.reset(Some(i))?;
                }
                if i >= warmup {
                    samples.push(dt);
                }
            }
        } else {
            let querier = self
                .private
                .bus
                .session()
                .declare_querier(key.clone())
                .timeout(Duration::from_secs(5))
                .wait()
                .map_err(zenoh)?;
            // Wait for the peer's queryable.
            let deadline = Instant::now() + Duration::from_secs(20);
            while !querier.matching_status().wait().map_err(zenoh)?.matching() {
                if Instant::now() > deadline {
                    return Err(BenchError::NoPeer);
                }
                std::thread::sleep(Duration::from_millis(20));
            }
            for i in 0..n + warmup {
                let start = Instant::now();
                let replies = querier.get().wait().map_err(zenoh)?;
                let reply = replies
                    .recv()
                    .map_err(|e| BenchError::NoReply(e.to_string()))?;
                std::hint::black_box(reply);
                let dt = start.elapsed();
                if i >= warmup {
                    samples.push(dt);
                }
            }
        }
        drop(child.stdin.take());
        let _ = child.wait();
        Ok(median(
            samples.iter().map(|d| d.as_secs_f64() * 1e6).collect(),
        ))
    }
}
