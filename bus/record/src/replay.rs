//! [`replay`]: republishes a recording's messages on their keys, with their Zenoh encodings,
//! in the recorded order and timing scaled by a rate, or as fast as possible; either way with
//! congestion control `Block`, so nothing is dropped on the way (`--max` is lossless). Only
//! the bus's own channels are published: not joins and leaves (they belonged to the recorded
//! processes), nor the derived Foxglove and spec channels.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use skillbus_bus::{Bus, BusError};
use zenoh::Wait;
use zenoh::bytes::Encoding;
use zenoh::key_expr::OwnedKeyExpr;
use zenoh::qos::CongestionControl;

use crate::file::{LIVELINESS_TOPIC, RecordError, ZENOH_ENCODING, load, messages};

/// How to replay.
#[derive(Debug, Clone, PartialEq)]
pub struct ReplayConfig {
    /// Recorded time runs this many times faster; `None`: as fast as possible.
    pub rate: Option<f64>,
    /// Seconds after the first message to start and end at.
    pub start: Option<f64>,
    pub end: Option<f64>,
    /// Only topics matching these key expressions (relative); empty: all.
    pub keys: Vec<String>,
    /// Times through the recording (at least 1).
    pub passes: u32,
}

/// What a replay published.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ReplayStats {
    pub messages: u64,
    pub skipped: u64,
}

/// Replays `paths` on `bus` (keys under its namespace), one after the other as one recording
/// (the files of a split recording, in order).
///
/// # Errors
/// A file cannot be read, or a put fails.
pub fn replay(
    bus: &Bus,
    paths: &[PathBuf],
    config: &ReplayConfig,
) -> Result<ReplayStats, RecordError> {
    let files = paths
        .iter()
        .map(|p| load(p))
        .collect::<Result<Vec<_>, _>>()?;
    let keys = bus.keys();
    let only: Vec<OwnedKeyExpr> = config
        .keys
        .iter()
        .map(|k| {
            OwnedKeyExpr::autocanonize(k.clone()).map_err(|e| {
                RecordError::Bus(BusError::Declare {
                    what: "replayed key expression",
                    key: k.clone(),
                    reason: e.to_string(),
                })
            })
        })
        .collect::<Result<_, _>>()?;
    let mut stats = ReplayStats::default();
    for _ in 0..config.passes.max(1) {
        let mut first: Option<u64> = None;
        let began = Instant::now();
        for (name, bytes) in &files {
            for m in messages(name, bytes)? {
                let Ok(m) = m else { break };
                let t0 = *first.get_or_insert(m.log_time);
                let offset = m.log_time.saturating_sub(t0) as f64 / 1e9;
                let topic = m.channel.topic.as_str();
                // Only the bus's own messages: derived channels carry no Zenoh encoding.
                let wanted = topic != LIVELINESS_TOPIC
                    && m.channel.metadata.contains_key(ZENOH_ENCODING)
                    && config.start.is_none_or(|s| offset >= s)
                    && config.end.is_none_or(|e| offset <= e)
                    && (only.is_empty()
                        || OwnedKeyExpr::autocanonize(topic.to_owned())
                            .is_ok_and(|k| only.iter().any(|o| o.intersects(&k))));
                if !wanted {
                    stats.skipped += 1;
                    continue;
                }
                if let Some(rate) = config.rate.filter(|r| *r > 0.0) {
                    let due = (offset - config.start.unwrap_or(0.0)).max(0.0) / rate;
                    let wait = due - began.elapsed().as_secs_f64();
                    if wait > 0.0 {
                        std::thread::sleep(Duration::from_secs_f64(wait));
                    }
                }
                let encoding = m
                    .channel
                    .metadata
                    .get(ZENOH_ENCODING)
                    .map_or(Encoding::default(), |e| Encoding::from(e.as_str()));
                let key = keys.under(topic);
                bus.session()
                    .put(key.clone(), m.data.into_owned())
                    .encoding(encoding)
                    .congestion_control(CongestionControl::Block)
                    .wait()
                    .map_err(|e| BusError::Publish {
                        key,
                        reason: e.to_string(),
                    })?;
                stats.messages += 1;
            }
        }
    }
    Ok(stats)
}
