//! Throughput: a peer publishes, this process subscribes and counts arrivals.

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

use zenoh::Wait;

use super::{BenchError, Harness, PeerKind, median, zenoh};
use crate::codec;
use crate::endpoints::Update;
use crate::msg::Transition;

/// Medians of messages per second received, over interleaved runs.
#[derive(Debug, Clone, PartialEq)]
pub struct Throughputs {
    /// The length of an encoded example Transition, the raw same-size payload.
    pub transition_bytes: usize,
    /// Raw Zenoh, 8-byte payloads.
    pub raw8: f64,
    /// Raw Zenoh, payloads of `transition_bytes`.
    pub raw_equal: f64,
    /// Typed Transitions.
    pub typed: f64,
    /// Runs that ended before every message arrived: kind, received, sent.
    pub short: Vec<(PeerKind, u64, u64)>,
}

impl Throughputs {
    /// The report: a line per run that fell short, then one per kind, the typed Transitions
    /// against raw Zenoh of the same and of 8-byte payloads.
    pub fn lines(&self) -> Vec<String> {
        let mut lines: Vec<String> = self
            .short
            .iter()
            .map(|(kind, received, n)| format!("  ({kind:?}: received {received} of {n})"))
            .collect();
        let (raw8, raw_eq, typed, eq) =
            (self.raw8, self.raw_equal, self.typed, self.transition_bytes);
        lines.push(format!(
            "  raw zenoh, 8-byte payload         {raw8:>10.0} msg/s"
        ));
        lines.push(format!(
            "  raw zenoh, {eq}-byte payload       {raw_eq:>10.0} msg/s"
        ));
        lines.push(format!(
            "  skillbus Transition ({eq} bytes)   {typed:>10.0} msg/s  = {:.0} % of raw same size, {:.0} % of raw 8-byte",
            100.0 * typed / raw_eq,
            100.0 * typed / raw8
        ));
        lines
    }
}

impl Harness {
    /// `rounds` interleaved runs of `messages` messages of each kind.
    pub fn throughputs(&self, messages: u64, rounds: usize) -> Result<Throughputs, BenchError> {
        let transition_bytes = codec::encode(&Transition::example())?.len();
        let (mut raw8, mut raw_eq, mut typed, mut short) =
            (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        for _ in 0..rounds.max(1) {
            raw8.push(self.throughput(PeerKind::Raw8, messages, &mut short)?);
            raw_eq.push(self.throughput(PeerKind::RawEqual, messages, &mut short)?);
            typed.push(self.throughput(PeerKind::Typed, messages, &mut short)?);
        }
        Ok(Throughputs {
            transition_bytes,
            raw8: median(raw8),
            raw_equal: median(raw_eq),
            typed: median(typed),
            short,
        })
    }

    /// Subscribes, starts a publishing peer, and returns received messages per second.
    fn throughput(
        &self,
        kind: PeerKind,
        n: u64,
        short: &mut Vec<(PeerKind, u64, u64)>,
    ) -> Result<f64, BenchError> {
        let key = self.key(kind);
        // Arrival times as nanoseconds since `base`, in atomics: the counting itself must cost
        // next to nothing, or it would hide the difference being measured.
        let base = Instant::now();
        let count = Arc::new(AtomicU64::new(0));
        let first = Arc::new(AtomicU64::new(0));
        let last = Arc::new(AtomicU64::new(0));
        let on_msg = {
            let (count, first, last) = (count.clone(), first.clone(), last.clone());
            move || {
                let now = base.elapsed().as_nanos() as u64;
                if count.fetch_add(1, Ordering::Relaxed) == 0 {
                    first.store(now, Ordering::Relaxed);
                }
                last.store(now, Ordering::Relaxed);
            }
        };
        let _raw_sub;
        let _typed_sub;
        if kind == PeerKind::Typed {
            _typed_sub = Some(self.private.bus.subscribe::<Transition, _>(
                key.clone(),
                move |u| {
                    if let Update::Put { value, .. } = u {
                        std::hint::black_box(value);
                        on_msg();
                    }
                },
            )?);
        } else {
            _raw_sub = Some(
                self.private
                    .bus
                    .session()
                    .declare_subscriber(key.clone())
                    .callback(move |s| {
                        std::hint::black_box(s.payload().len());
                        on_msg();
                    })
                    .wait()
                    .map_err(zenoh)?,
            );
        }
        let mut child = self.spawn(kind, &key, n)?;
        let deadline = Instant::now() + Duration::from_secs(120);
        let mut idle_since = Instant::now();
        let mut seen = 0;
        while count.load(Ordering::Relaxed) < n && Instant::now() < deadline {
            std::thread::sleep(Duration::from_millis(20));
            let c = count.load(Ordering::Relaxed);
            if c != seen {
                seen = c;
                idle_since = Instant::now();
            } else if c > 0 && idle_since.elapsed() > Duration::from_secs(2) {
                break;
            }
        }
        let _ = child.wait();
        let received = count.load(Ordering::Relaxed);
        if received < 2 {
            return Err(BenchError::NoMessages(kind));
        }
        if received < n {
            short.push((kind, received, n));
        }
        let span = (last.load(Ordering::Relaxed) - first.load(Ordering::Relaxed)) as f64 * 1e-9;
        Ok((received - 1) as f64 / span.max(1e-9))
    }
}
