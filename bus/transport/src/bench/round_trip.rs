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
    /// A raw Zenoh put of 8 bytes echoed back by a put (express).
    pub ping_pong_us: f64,
    /// 8 bytes over a plain TCP connection and back (no delay): the floor.
    pub tcp_us: f64,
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
                "  raw zenoh put/put ping-pong (8 B) {:>6.1} µs",
                self.ping_pong_us
            ),
            format!(
                "  plain TCP ping-pong (8 B)        {:>7.1} µs  (the floor)",
                self.tcp_us
            ),
            format!(
                "  RemoteEnv step (Pinball)         {env:>7.1} µs  = {:.2}× the fastest raw Zenoh round trip, {:.1}× TCP",
                env / raw.min(self.ping_pong_us),
                env / self.tcp_us
            ),
        ]
    }
}

impl Harness {
    /// `rounds` interleaved runs of `n` round trips of each kind.
    pub fn round_trips(&self, n: u64, rounds: usize) -> Result<RoundTrips, BenchError> {
        let (mut raw, mut ping, mut tcp, mut env) =
            (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        for _ in 0..rounds.max(1) {
            raw.push(self.round_trip(PeerKind::RawQueryable, n)?);
            ping.push(self.round_trip(PeerKind::RawEcho, n)?);
            tcp.push(self.tcp_round_trip(n)?);
            env.push(self.round_trip(PeerKind::Env, n)?);
        }
        Ok(RoundTrips {
            raw_us: median(raw),
            ping_pong_us: median(ping),
            tcp_us: median(tcp),
            env_us: median(env),
        })
    }

    /// `n` round trips of 8 bytes over loopback TCP with a peer process: the median, in µs.
    fn tcp_round_trip(&self, n: u64) -> Result<f64, BenchError> {
        use std::io::{Read, Write};
        let listener = std::net::TcpListener::bind("127.0.0.1:0").map_err(BenchError::Tcp)?;
        let addr = listener.local_addr().map_err(BenchError::Tcp)?.to_string();
        let mut child = self.spawn(PeerKind::TcpEcho, &addr, 0)?;
        let (mut stream, _) = listener.accept().map_err(BenchError::Tcp)?;
        stream.set_nodelay(true).map_err(BenchError::Tcp)?;
        let warmup = (n / 10).max(100);
        let mut samples = Vec::with_capacity(n as usize);
        let mut frame = [0u8; 8];
        for i in 0..n + warmup {
            let start = Instant::now();
            stream.write_all(&frame).map_err(BenchError::Tcp)?;
            stream.read_exact(&mut frame).map_err(BenchError::Tcp)?;
            if i >= warmup {
                samples.push(start.elapsed().as_secs_f64() * 1e6);
            }
        }
        drop(stream);
        drop(child.stdin.take());
        let _ = child.wait();
        Ok(median(samples))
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
        } else if kind == PeerKind::RawEcho {
            let (tx, rx) = std::sync::mpsc::channel();
            let _pong = self
                .private
                .bus
                .session()
                .declare_subscriber(format!("{key}/pong"))
                .callback(move |_| {
                    let _ = tx.send(());
                })
                .wait()
                .map_err(zenoh)?;
            let ping = self
                .private
                .bus
                .session()
                .declare_publisher(format!("{key}/ping"))
                .congestion_control(zenoh::qos::CongestionControl::Block)
                .express(true)
                .wait()
                .map_err(zenoh)?;
            let deadline = Instant::now() + Duration::from_secs(20);
            while !ping.matching_status().wait().map_err(zenoh)?.matching() {
                if Instant::now() > deadline {
                    return Err(BenchError::NoPeer);
                }
                std::thread::sleep(Duration::from_millis(20));
            }
            // The echo's own subscription may lag its declaration: ping until one comes back.
            loop {
                ping.put(vec![0u8; 8]).wait().map_err(zenoh)?;
                if rx.recv_timeout(Duration::from_millis(200)).is_ok() {
                    break;
                }
                if Instant::now() > deadline {
                    return Err(BenchError::NoPeer);
                }
            }
            while rx.try_recv().is_ok() {}
            for i in 0..n + warmup {
                let start = Instant::now();
                ping.put(vec![0u8; 8]).wait().map_err(zenoh)?;
                rx.recv_timeout(Duration::from_secs(5))
                    .map_err(|e| BenchError::NoReply(e.to_string()))?;
                let dt = start.elapsed();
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
