//! [`Info`]: what a recording holds — its duration, the messages of each channel with their
//! schemas, its size and compression — from the summary of a complete file, or by reading a
//! file cut short (a recorder killed outright) up to its last whole chunk; anything that is not
//! MCAP is refused, naming the file.

use std::collections::BTreeMap;
use std::path::Path;

use crate::file::{RecordError, load, messages};

/// One channel of a recording.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct ChannelInfo {
    pub topic: String,
    /// The skillbus schema name (`None` for liveliness and schemaless messages).
    pub schema: Option<String>,
    pub message_encoding: String,
    pub messages: u64,
}

/// What a recording holds.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Info {
    pub path: String,
    pub bytes: u64,
    pub messages: u64,
    /// First and last message times, nanoseconds since the Unix epoch (0 when empty).
    pub start_ns: u64,
    pub end_ns: u64,
    pub channels: Vec<ChannelInfo>,
    pub chunks: u64,
    /// Compression of the chunks (e.g. `zstd`) and the compressed and uncompressed bytes.
    pub compression: String,
    pub compressed_bytes: u64,
    pub uncompressed_bytes: u64,
    /// `false` when the file has no summary (cut short): its figures come from reading it.
    pub complete: bool,
}

impl Info {
    /// Reads what `path` holds.
    ///
    /// # Errors
    /// The file cannot be read or is not MCAP.
    pub fn read(path: &Path) -> Result<Info, RecordError> {
        let (name, bytes) = load(path)?;
        let summary = mcap::Summary::read(&bytes).ok().flatten();
        match summary {
            Some(s) if s.stats.is_some() => Ok(from_summary(&name, bytes.len() as u64, &s)),
            _ => scan(&name, &bytes),
        }
    }

    /// Duration in seconds between the first and the last message.
    pub fn duration_seconds(&self) -> f64 {
        self.end_ns.saturating_sub(self.start_ns) as f64 / 1e9
    }

    /// The text `skillbus info` prints.
    pub fn render(&self) -> String {
        let mut out = String::new();
        let kib = |b: u64| b as f64 / 1024.0;
        out.push_str(&format!("file          {}\n", self.path));
        out.push_str(&format!("size          {:.1} KiB\n", kib(self.bytes)));
        if !self.complete {
            out.push_str("state         cut short (no summary): read up to its last whole chunk\n");
        }
        out.push_str(&format!("duration      {:.3} s\n", self.duration_seconds()));
        out.push_str(&format!("messages      {}\n", self.messages));
        if self.complete {
            let ratio = if self.compressed_bytes > 0 {
                self.uncompressed_bytes as f64 / self.compressed_bytes as f64
            } else {
                1.0
            };
            out.push_str(&format!(
                "chunks        {} ({}, {:.1} KiB of {:.1} KiB, {ratio:.1}×)\n",
                self.chunks,
                if self.compression.is_empty() {
                    "none"
                } else {
                    &self.compression
                },
                kib(self.compressed_bytes),
                kib(self.uncompressed_bytes)
            ));
        }
        let width = self
            .channels
            .iter()
            .map(|c| c.topic.len())
            .max()
            .unwrap_or(5)
            .max(5);
        out.push_str(&format!(
            "\n{:<width$}  {:>9}  SCHEMA\n",
            "TOPIC", "MESSAGES"
        ));
        for c in &self.channels {
            out.push_str(&format!(
                "{:<width$}  {:>9}  {}\n",
                c.topic,
                c.messages,
                c.schema.as_deref().unwrap_or(&c.message_encoding)
            ));
        }
        out
    }
}

fn from_summary(path: &str, size: u64, s: &mcap::Summary) -> Info {
    let stats = s.stats.clone().unwrap_or_default();
    let mut channels: Vec<ChannelInfo> = s
        .channels
        .iter()
        .map(|(id, c)| ChannelInfo {
            topic: c.topic.clone(),
            schema: c.schema.as_ref().map(|x| x.name.clone()),
            message_encoding: c.message_encoding.clone(),
            messages: stats.channel_message_counts.get(id).copied().unwrap_or(0),
        })
        .collect();
    channels.sort_by(|a, b| a.topic.cmp(&b.topic));
    let compression = s
        .chunk_indexes
        .first()
        .map(|c| c.compression.clone())
        .unwrap_or_default();
    Info {
        path: path.to_owned(),
        bytes: size,
        messages: stats.message_count,
        start_ns: stats.message_start_time,
        end_ns: stats.message_end_time,
        channels,
        chunks: s.chunk_indexes.len() as u64,
        compression,
        compressed_bytes: s.chunk_indexes.iter().map(|c| c.compressed_size).sum(),
        uncompressed_bytes: s.chunk_indexes.iter().map(|c| c.uncompressed_size).sum(),
        complete: true,
    }
}

/// Reads every message up to the first record that does not parse (a chunk cut short).
fn scan(path: &str, bytes: &[u8]) -> Result<Info, RecordError> {
    let stream = messages(path, bytes)?;
    let mut counts: BTreeMap<String, ChannelInfo> = BTreeMap::new();
    let (mut messages, mut start, mut end) = (0u64, u64::MAX, 0u64);
    for m in stream {
        let Ok(m) = m else { break };
        messages += 1;
        start = start.min(m.log_time);
        end = end.max(m.log_time);
        counts
            .entry(m.channel.topic.clone())
            .or_insert_with(|| ChannelInfo {
                topic: m.channel.topic.clone(),
                schema: m.channel.schema.as_ref().map(|x| x.name.clone()),
                message_encoding: m.channel.message_encoding.clone(),
                messages: 0,
            })
            .messages += 1;
    }
    Ok(Info {
        path: path.to_owned(),
        bytes: bytes.len() as u64,
        messages,
        start_ns: if messages == 0 { 0 } else { start },
        end_ns: end,
        channels: counts.into_values().collect(),
        chunks: 0,
        compression: String::new(),
        compressed_bytes: 0,
        uncompressed_bytes: 0,
        complete: false,
    })
}
