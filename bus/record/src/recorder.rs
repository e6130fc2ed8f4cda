//! [`Recorder`]: subscribes to key expressions of the namespace (and to its liveliness tokens)
//! and writes every message into a [`Recording`] on its own thread, as it arrives. Chunks are
//! closed at least every [`FLUSH_EVERY`], so a recorder killed outright leaves a file readable
//! up to the last closed chunk; [`Recorder::stop`] writes the indexes and the summary.

use std::fs::File;
use std::io::BufWriter;
use std::path::PathBuf;
use std::sync::mpsc::{self, Receiver, RecvTimeoutError, Sender};
use std::thread::JoinHandle;
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

use skillbus_bus::{Bus, BusError};
use zenoh::Wait;
use zenoh::sample::SampleKind;

use crate::file::{RecordError, Recording};

/// The longest a message waits in an open chunk.
pub const FLUSH_EVERY: Duration = Duration::from_secs(1);

/// What to record, and where.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordConfig {
    /// Key expressions relative to the namespace (`sim/*/transitions`); empty: everything.
    pub keys: Vec<String>,
    /// Keys (relative) left out even when a recorded expression matches them.
    pub exclude: Vec<String>,
    pub path: PathBuf,
}

/// Messages written so far.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct RecordStats {
    pub messages: u64,
    pub liveliness: u64,
}

enum Item {
    Message {
        topic: String,
        encoding: String,
        payload: Vec<u8>,
        time_ns: u64,
    },
    Alive {
        key: String,
        joined: bool,
        time_ns: u64,
    },
}

/// A running recorder.
pub struct Recorder {
    tx: Option<Sender<Item>>,
    _subscribers: Vec<zenoh::pubsub::Subscriber<()>>,
    _liveliness: zenoh::pubsub::Subscriber<()>,
    writer: Option<JoinHandle<Result<(RecordStats, mcap::read::Summary), RecordError>>>,
}

impl std::fmt::Debug for Recorder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Recorder").finish_non_exhaustive()
    }
}

fn now_ns() -> u64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| u64::try_from(d.as_nanos()).unwrap_or(u64::MAX))
}

impl Recorder {
    /// Creates the file and starts recording.
    ///
    /// # Errors
    /// The file cannot be created, or a subscription cannot be declared.
    pub fn start(bus: &Bus, config: RecordConfig) -> Result<Recorder, RecordError> {
        let path = config.path.display().to_string();
        let file = File::create(&config.path).map_err(|source| RecordError::Io {
            path: path.clone(),
            source,
        })?;
        let recording = Recording::new(BufWriter::new(file), &path)?;
        let (tx, rx) = mpsc::channel();
        let writer = std::thread::Builder::new()
            .name("recorder".into())
            .spawn(move || write_loop(recording, &rx))
            .map_err(|source| RecordError::Io {
                path: path.clone(),
                source,
            })?;
        let keys = bus.keys().clone();
        let expressions: Vec<String> = if config.keys.is_empty() {
            vec![keys.under("**")]
        } else {
            config.keys.iter().map(|k| keys.under(k)).collect()
        };
        let exclude: Vec<zenoh::key_expr::OwnedKeyExpr> = config
            .exclude
            .iter()
            .map(|k| {
                zenoh::key_expr::OwnedKeyExpr::autocanonize(keys.under(k)).map_err(|e| {
                    RecordError::Bus(BusError::Declare {
                        what: "excluded key expression",
                        key: k.clone(),
                        reason: e.to_string(),
                    })
                })
            })
            .collect::<Result<_, _>>()?;
        let mut subscribers = Vec::new();
        for key in expressions {
            let (tx, keys, exclude) = (tx.clone(), keys.clone(), exclude.clone());
            let sub = bus
                .session()
                .declare_subscriber(key.clone())
                .callback(move |sample| {
                    let k = sample.key_expr();
                    if exclude.iter().any(|x| x.intersects(k)) {
                        return;
                    }
                    let Some(topic) = keys.relative(k.as_str()) else {
                        return;
                    };
                    let _ = tx.send(Item::Message {
                        topic: topic.to_owned(),
                        encoding: sample.encoding().to_string(),
                        payload: sample.payload().to_bytes().into_owned(),
                        time_ns: now_ns(),
                    });
                })
                .wait()
                .map_err(|e| BusError::Declare {
                    what: "recording subscriber",
                    key,
                    reason: e.to_string(),
                })?;
            subscribers.push(sub);
        }
        let alive_key = keys.all_alive();
        let alive_tx = tx.clone();
        let liveliness = bus
            .session()
            .liveliness()
            .declare_subscriber(alive_key.clone())
            .history(true)
            .callback(move |sample| {
                let Some(key) = keys.relative(sample.key_expr().as_str()) else {
                    return;
                };
                let _ = alive_tx.send(Item::Alive {
                    key: key.to_owned(),
                    joined: sample.kind() == SampleKind::Put,
                    time_ns: now_ns(),
                });
            })
            .wait()
            .map_err(|e| BusError::Declare {
                what: "liveliness subscriber",
                key: alive_key,
                reason: e.to_string(),
            })?;
        Ok(Recorder {
            tx: Some(tx),
            _subscribers: subscribers,
            _liveliness: liveliness,
            writer: Some(writer),
        })
    }

    /// Stops recording and completes the file (indexes and summary).
    ///
    /// # Errors
    /// The file could not be written.
    pub fn stop(mut self) -> Result<(RecordStats, mcap::read::Summary), RecordError> {
        self.tx = None;
        self._subscribers.clear();
        let handle = self.writer.take();
        drop(self);
        match handle.map(JoinHandle::join) {
            Some(Ok(result)) => result,
            _ => Err(RecordError::Io {
                path: "recording".into(),
                source: std::io::Error::other("the recorder thread panicked"),
            }),
        }
    }
}

fn write_loop(
    mut recording: Recording<BufWriter<File>>,
    rx: &Receiver<Item>,
) -> Result<(RecordStats, mcap::read::Summary), RecordError> {
    let mut stats = RecordStats::default();
    let mut last_flush = Instant::now();
    let mut dirty = false;
    loop {
        match rx.recv_timeout(FLUSH_EVERY / 4) {
            Ok(Item::Message {
                topic,
                encoding,
                payload,
                time_ns,
            }) => {
                recording.write(&topic, &encoding, &payload, time_ns)?;
                stats.messages += 1;
                dirty = true;
            }
            Ok(Item::Alive {
                key,
                joined,
                time_ns,
            }) => {
                recording.write_liveliness(&key, joined, time_ns)?;
                stats.liveliness += 1;
                dirty = true;
            }
            Err(RecvTimeoutError::Timeout) => {}
            Err(RecvTimeoutError::Disconnected) => break,
        }
        if dirty && last_flush.elapsed() >= FLUSH_EVERY {
            recording.flush()?;
            last_flush = Instant::now();
            dirty = false;
        }
    }
    let summary = recording.finish()?;
    Ok((stats, summary))
}
