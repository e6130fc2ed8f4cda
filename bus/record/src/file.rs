//! The recording format: an MCAP file (zstd chunks, message and chunk indexes, a summary)
//! with one channel per key. A channel's topic is its key relative to the namespace
//! (`sim/pinball/transitions`), its message encoding `cbor` (skillbus payloads are CBOR), its
//! schema the skillbus schema the message was published with (the part of the Zenoh encoding
//! after `;`, e.g. `skillbus.Transition.v1`; no schema data: MCAP's "no schema available"), and
//! its metadata `zenoh_encoding`, the whole Zenoh encoding, so a replay publishes exactly what
//! was received. Joins and leaves of processes are JSON messages
//! `{"key": "alive/{role}/{instance}", "event": "join" | "leave"}` on [`LIVELINESS_TOPIC`].

use std::collections::{BTreeMap, HashMap};
use std::io::{Seek, Write};

use skillbus_bus::msg::{EnvSpec, Message};

use crate::foxglove::schemas::{self, Schema};

/// The channel of liveliness joins and leaves.
pub const LIVELINESS_TOPIC: &str = "_liveliness";
/// The channels of environment specs: `_spec/{env}`.
pub const SPEC_TOPIC: &str = "_spec/";
/// The channel metadata key holding the Zenoh encoding.
pub const ZENOH_ENCODING: &str = "zenoh_encoding";
/// Chunks are closed at this size (and at least every second by the recorder).
pub const CHUNK_BYTES: u64 = 1 << 20;

/// Why a recording could not be written or read.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    #[error("{path}: {source}")]
    Io {
        path: String,
        #[source]
        source: std::io::Error,
    },
    #[error("{path}: {source}")]
    Mcap {
        path: String,
        #[source]
        source: mcap::McapError,
    },
    #[error("{path}: not an MCAP file (it does not start with the MCAP magic bytes)")]
    NotMcap { path: String },
    #[error(transparent)]
    Bus(#[from] skillbus_bus::BusError),
}

/// The bytes of the recording at `path` and its name for errors; anything that is not MCAP is
/// refused.
pub(crate) fn load(path: &std::path::Path) -> Result<(String, Vec<u8>), RecordError> {
    let name = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|source| RecordError::Io {
        path: name.clone(),
        source,
    })?;
    check_magic(&name, &bytes)?;
    Ok((name, bytes))
}

/// The messages of a recording in file order, also of a file cut short (they end at its last
/// whole chunk: iterate until the first error).
pub(crate) fn messages<'a>(
    name: &str,
    bytes: &'a [u8],
) -> Result<mcap::MessageStream<'a>, RecordError> {
    mcap::MessageStream::new_with_options(bytes, mcap::read::Options::IgnoreEndMagic.into())
        .map_err(|e| mcap_err(name, e))
}

/// Refuses `bytes` that are not an MCAP file (a recording cut short still starts right).
fn check_magic(path: &str, bytes: &[u8]) -> Result<(), RecordError> {
    if bytes.starts_with(mcap::MAGIC) {
        Ok(())
    } else {
        Err(RecordError::NotMcap {
            path: path.to_owned(),
        })
    }
}

/// An MCAP recording being written: channels are added as new keys appear.
pub struct Recording<W: Write + Seek> {
    writer: mcap::Writer<Counted<W>>,
    path: String,
    schemas: HashMap<String, u16>,
    channels: HashMap<String, u16>,
    sequence: u32,
    end: std::sync::Arc<std::sync::atomic::AtomicU64>,
}

impl<W: Write + Seek> std::fmt::Debug for Recording<W> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Recording")
            .field("path", &self.path)
            .field("channels", &self.channels.len())
            .finish_non_exhaustive()
    }
}

impl<W: Write + Seek> Recording<W> {
    /// Starts a recording into `w`; `path` names it in errors.
    ///
    /// # Errors
    /// The header cannot be written.
    pub fn new(w: W, path: &str) -> Result<Recording<W>, RecordError> {
        let end = std::sync::Arc::new(std::sync::atomic::AtomicU64::new(0));
        let writer = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .chunk_size(Some(CHUNK_BYTES))
            .profile("")
            .library(concat!("skillbus-record ", env!("CARGO_PKG_VERSION")))
            .create(Counted {
                inner: w,
                pos: 0,
                end: end.clone(),
            })
            .map_err(|e| mcap_err(path, e))?;
        Ok(Recording {
            writer,
            path: path.to_owned(),
            schemas: HashMap::new(),
            channels: HashMap::new(),
            sequence: 0,
            end,
        })
    }

    /// Appends one message received on `topic` (relative key) with Zenoh encoding `encoding`
    /// at `time_ns` (nanoseconds since the Unix epoch).
    ///
    /// # Errors
    /// The file cannot be written.
    pub fn write(
        &mut self,
        topic: &str,
        encoding: &str,
        payload: &[u8],
        time_ns: u64,
    ) -> Result<(), RecordError> {
        let channel = self.channel(topic, encoding)?;
        self.append(channel, payload, time_ns)
    }

    fn append(&mut self, channel: u16, payload: &[u8], time_ns: u64) -> Result<(), RecordError> {
        self.sequence = self.sequence.wrapping_add(1);
        let header = mcap::records::MessageHeader {
            channel_id: channel,
            sequence: self.sequence,
            log_time: time_ns,
            publish_time: time_ns,
        };
        self.writer
            .write_to_known_channel(&header, payload)
            .map_err(|e| mcap_err(&self.path, e))
    }

    /// Appends a join (`joined`) or leave of the process whose liveliness key is `key`.
    ///
    /// # Errors
    /// The file cannot be written.
    pub fn write_liveliness(
        &mut self,
        key: &str,
        joined: bool,
        time_ns: u64,
    ) -> Result<(), RecordError> {
        let event = serde_json::json!({"key": key, "event": if joined { "join" } else { "leave" }});
        let bytes = event.to_string().into_bytes();
        self.write_derived(LIVELINESS_TOPIC, &schemas::LIVELINESS, &bytes, time_ns)
    }

    /// Appends a JSON message of a derived channel (one the recorder makes, not a bus key:
    /// it has no Zenoh encoding, so replay leaves it out).
    ///
    /// # Errors
    /// The file cannot be written.
    pub fn write_derived(
        &mut self,
        topic: &str,
        schema: &Schema,
        json: &[u8],
        time_ns: u64,
    ) -> Result<(), RecordError> {
        let channel = match self.channels.get(topic) {
            Some(&id) => id,
            None => {
                let schema_id = self.schema(schema.name, "jsonschema", &schema.bytes())?;
                self.add_channel(topic, schema_id, "json", BTreeMap::new())?
            }
        };
        self.append(channel, json, time_ns)
    }

    /// Appends an environment's spec (CBOR, as `sim/{env}/spec` answered it) on
    /// `_spec/{env}`: offline tools read the env's abstractions and geometry there.
    ///
    /// # Errors
    /// The file cannot be written.
    pub fn write_spec(&mut self, env: &str, cbor: &[u8], time_ns: u64) -> Result<(), RecordError> {
        let topic = format!("{SPEC_TOPIC}{env}");
        let channel = match self.channels.get(&topic) {
            Some(&id) => id,
            None => {
                let schema_id = self.schema(&EnvSpec::schema_id(), "", &[])?;
                self.add_channel(&topic, schema_id, "cbor", BTreeMap::new())?
            }
        };
        self.append(channel, cbor, time_ns)
    }

    /// Bytes written to the file so far (chunks still open are not counted).
    pub fn bytes_written(&self) -> u64 {
        self.end.load(std::sync::atomic::Ordering::Relaxed)
    }

    /// Closes the current chunk, so everything written so far survives a crash.
    ///
    /// # Errors
    /// The file cannot be written.
    pub fn flush(&mut self) -> Result<(), RecordError> {
        self.writer.flush().map_err(|e| mcap_err(&self.path, e))
    }

    /// Writes the indexes and summary; the file is complete.
    ///
    /// # Errors
    /// The file cannot be written.
    pub fn finish(mut self) -> Result<mcap::read::Summary, RecordError> {
        self.writer.finish().map_err(|e| mcap_err(&self.path, e))
    }

    fn channel(&mut self, topic: &str, encoding: &str) -> Result<u16, RecordError> {
        if let Some(&id) = self.channels.get(topic) {
            return Ok(id);
        }
        let (message_encoding, schema_name) = match encoding.split_once(';') {
            Some((_, schema)) => ("cbor", Some(schema)),
            None if encoding == "application/json" => ("json", None),
            None => ("", None),
        };
        let schema = match schema_name {
            None => 0,
            Some(name) => self.schema(name, "", &[])?,
        };
        let metadata = BTreeMap::from([(ZENOH_ENCODING.to_owned(), encoding.to_owned())]);
        self.add_channel(topic, schema, message_encoding, metadata)
    }

    fn schema(&mut self, name: &str, encoding: &str, data: &[u8]) -> Result<u16, RecordError> {
        if let Some(&id) = self.schemas.get(name) {
            return Ok(id);
        }
        let id = self
            .writer
            .add_schema(name, encoding, data)
            .map_err(|e| mcap_err(&self.path, e))?;
        self.schemas.insert(name.to_owned(), id);
        Ok(id)
    }

    fn add_channel(
        &mut self,
        topic: &str,
        schema: u16,
        message_encoding: &str,
        metadata: BTreeMap<String, String>,
    ) -> Result<u16, RecordError> {
        let id = self
            .writer
            .add_channel(schema, topic, message_encoding, &metadata)
            .map_err(|e| mcap_err(&self.path, e))?;
        self.channels.insert(topic.to_owned(), id);
        Ok(id)
    }
}

/// A writer that knows how far its file reaches.
struct Counted<W> {
    inner: W,
    pos: u64,
    end: std::sync::Arc<std::sync::atomic::AtomicU64>,
}

impl<W> Counted<W> {
    fn reach(&self) {
        self.end
            .fetch_max(self.pos, std::sync::atomic::Ordering::Relaxed);
    }
}

impl<W: Write> Write for Counted<W> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let n = self.inner.write(buf)?;
        self.pos += n as u64;
        self.reach();
        Ok(n)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.inner.flush()
    }
}

impl<W: Seek> Seek for Counted<W> {
    fn seek(&mut self, to: std::io::SeekFrom) -> std::io::Result<u64> {
        self.pos = self.inner.seek(to)?;
        self.reach();
        Ok(self.pos)
    }
}

pub(crate) fn mcap_err(path: &str, source: mcap::McapError) -> RecordError {
    RecordError::Mcap {
        path: path.to_owned(),
        source,
    }
}
