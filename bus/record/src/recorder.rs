//! [`Recorder`]: subscribes to key expressions of the namespace (and to its liveliness tokens)
//! and writes every message into a [`Recording`] on its own thread, as it arrives. Chunks are
//! closed at least every [`FLUSH_EVERY`], so a recorder killed outright leaves a file readable
//! up to the last closed chunk; [`Recorder::stop`] writes the indexes and the summary.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError, Sender};
use std::thread::JoinHandle;
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

use skillbus_bus::msg::EnvSpec;
use skillbus_bus::{Bus, BusError, Name, codec};
use zenoh::Wait;
use zenoh::sample::SampleKind;

use crate::file::{RecordError, Recording};
use crate::foxglove::{ViewConfig, Views};

/// How long a spec query waits.
const SPEC_TIMEOUT: Duration = Duration::from_secs(3);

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
    /// The Foxglove views beside the raw channels (`None`: raw channels only).
    pub views: Option<ViewConfig>,
    /// Start a new file (`NAME-1.mcap`, `NAME-2.mcap`, …) once one reaches this many bytes;
    /// a file may pass it by up to one chunk.
    pub split_bytes: Option<u64>,
}

/// What a recording wrote.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct RecordStats {
    /// Messages of the bus's keys.
    pub messages: u64,
    pub liveliness: u64,
    /// Messages of the derived (Foxglove and spec) channels.
    pub derived: u64,
    /// The files written, in order.
    pub files: Vec<PathBuf>,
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
    /// Finish the file (the spec asker holds a sender, so the channel never closes alone).
    Stop,
    /// The answer to a spec the views wanted: CBOR, or why not.
    Spec {
        env: String,
        spec: Result<Vec<u8>, String>,
        time_ns: u64,
    },
}

/// A running recorder.
pub struct Recorder {
    tx: Option<Sender<Item>>,
    _subscribers: Vec<zenoh::pubsub::Subscriber<()>>,
    _liveliness: zenoh::pubsub::Subscriber<()>,
    writer: Option<JoinHandle<Result<RecordStats, RecordError>>>,
}

impl Drop for Recorder {
    /// A recorder dropped without [`Recorder::stop`] still completes its file.
    fn drop(&mut self) {
        if let Some(tx) = self.tx.take() {
            let _ = tx.send(Item::Stop);
        }
    }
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
        let sink = Sink::create(config.path.clone(), config.split_bytes)?;
        let (tx, rx) = mpsc::channel();
        let spec_asker = SpecAsker {
            bus: bus.clone(),
            tx: tx.clone(),
        };
        let views = config.views.map(Views::new);
        let writer = std::thread::Builder::new()
            .name("recorder".into())
            .spawn(move || write_loop(sink, views, &spec_asker, &rx))
            .map_err(|source| RecordError::Io {
                path: config.path.display().to_string(),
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
    pub fn stop(mut self) -> Result<RecordStats, RecordError> {
        if let Some(tx) = self.tx.take() {
            let _ = tx.send(Item::Stop);
        }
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

/// Asks specs on its own thread, so the writer never waits for the bus.
struct SpecAsker {
    bus: Bus,
    tx: Sender<Item>,
}

impl SpecAsker {
    fn ask(&self, env: String) {
        let (bus, tx) = (self.bus.clone(), self.tx.clone());
        let asked = std::thread::Builder::new()
            .name("recorder-spec".into())
            .spawn(move || {
                let spec = Name::new("env", env.as_str())
                    .map_err(|e| e.to_string())
                    .and_then(|name| {
                        bus.get::<EnvSpec>(&bus.keys().sim_spec(&name), SPEC_TIMEOUT)
                            .map_err(|e| e.to_string())
                    })
                    .and_then(|spec| codec::encode(&spec).map_err(|e| e.to_string()));
                let _ = tx.send(Item::Spec {
                    env,
                    spec,
                    time_ns: now_ns(),
                });
            });
        if let Err(e) = asked {
            tracing::warn!("recorder: cannot ask a spec: {e}");
        }
    }
}

/// The file being written, and the next one when it is full.
struct Sink {
    base: PathBuf,
    split_bytes: Option<u64>,
    recording: Recording<BufWriter<File>>,
    files: Vec<PathBuf>,
    /// The specs received, written again at the start of every file.
    specs: BTreeMap<String, Vec<u8>>,
}

impl Sink {
    fn create(base: PathBuf, split_bytes: Option<u64>) -> Result<Sink, RecordError> {
        let recording = open(&base)?;
        Ok(Sink {
            files: vec![base.clone()],
            base,
            split_bytes,
            recording,
            specs: BTreeMap::new(),
        })
    }

    /// Starts the next file when this one is full; `true` when it did.
    fn split_if_full(&mut self, time_ns: u64) -> Result<bool, RecordError> {
        if self
            .split_bytes
            .is_none_or(|max| self.recording.bytes_written() < max)
        {
            return Ok(false);
        }
        let path = split_path(&self.base, self.files.len());
        let next = open(&path)?;
        std::mem::replace(&mut self.recording, next).finish()?;
        self.files.push(path);
        for (env, cbor) in &self.specs {
            self.recording.write_spec(env, cbor, time_ns)?;
        }
        Ok(true)
    }
}

fn open(path: &Path) -> Result<Recording<BufWriter<File>>, RecordError> {
    let name = path.display().to_string();
    let file = File::create(path).map_err(|source| RecordError::Io {
        path: name.clone(),
        source,
    })?;
    Recording::new(BufWriter::new(file), &name)
}

/// File `k` (from 1) after `base`: `run.mcap` → `run-1.mcap`.
pub fn split_path(base: &Path, k: usize) -> PathBuf {
    let stem = base
        .file_stem()
        .map_or_else(|| "recording".into(), |s| s.to_string_lossy().into_owned());
    let ext = base
        .extension()
        .map_or_else(|| "mcap".into(), |s| s.to_string_lossy().into_owned());
    base.with_file_name(format!("{stem}-{k}.{ext}"))
}

fn write_loop(
    mut sink: Sink,
    mut views: Option<Views>,
    asker: &SpecAsker,
    rx: &Receiver<Item>,
) -> Result<RecordStats, RecordError> {
    let mut stats = RecordStats::default();
    let mut last_flush = Instant::now();
    let mut dirty = false;
    loop {
        let derived = match rx.recv_timeout(FLUSH_EVERY / 4) {
            Ok(Item::Message {
                topic,
                encoding,
                payload,
                time_ns,
            }) => {
                if sink.split_if_full(time_ns)?
                    && let Some(v) = views.as_mut()
                {
                    v.restart();
                }
                sink.recording.write(&topic, &encoding, &payload, time_ns)?;
                stats.messages += 1;
                dirty = true;
                let schema = encoding.split_once(';').map(|(_, s)| s);
                match views.as_mut() {
                    Some(v) => {
                        let (out, wanted) = v.message(&topic, schema, &payload, time_ns);
                        if let Some(env) = wanted {
                            asker.ask(env);
                        }
                        out
                    }
                    None => Vec::new(),
                }
            }
            Ok(Item::Alive {
                key,
                joined,
                time_ns,
            }) => {
                sink.recording.write_liveliness(&key, joined, time_ns)?;
                stats.liveliness += 1;
                dirty = true;
                views
                    .as_mut()
                    .and_then(|v| v.alive(&key, joined, time_ns))
                    .into_iter()
                    .collect()
            }
            Ok(Item::Spec { env, spec, time_ns }) => {
                let decoded = spec.and_then(|cbor| {
                    codec::decode_unchecked::<EnvSpec>(&cbor)
                        .map(|s| (s, cbor))
                        .map_err(|e| e.to_string())
                });
                let answer = match &decoded {
                    Ok((spec, cbor)) => {
                        sink.recording.write_spec(&env, cbor, time_ns)?;
                        sink.specs.insert(env.clone(), cbor.clone());
                        stats.derived += 1;
                        Ok(spec)
                    }
                    Err(e) => Err(e.clone()),
                };
                match views.as_mut() {
                    Some(v) => v.spec(&env, answer, time_ns),
                    None => Vec::new(),
                }
            }
            Err(RecvTimeoutError::Timeout) => Vec::new(),
            Ok(Item::Stop) | Err(RecvTimeoutError::Disconnected) => break,
        };
        for d in derived {
            sink.recording
                .write_derived(&d.topic, &d.schema, &d.json, d.time_ns)?;
            stats.derived += 1;
            dirty = true;
        }
        if dirty && last_flush.elapsed() >= FLUSH_EVERY {
            sink.recording.flush()?;
            last_flush = Instant::now();
            dirty = false;
        }
    }
    sink.recording.finish()?;
    stats.files = sink.files;
    Ok(stats)
}
