//! Typed endpoints over Zenoh: publishers, subscribers, queryables and queries of [`Message`]s.
//!
//! Everything received is decoded against the expected schema; what cannot be decoded is counted
//! (per endpoint and per bus) and logged once per source, and the endpoint keeps going.

mod publish;
mod query;
mod queryable;
mod subscribe;
mod worker;

pub use publish::Publisher;
pub use query::{Pending, Querier, Reply};
pub use queryable::{Queryable, Request, Responder};
pub use subscribe::{Subscriber, Update};
pub use worker::{WorkerQueryable, WorkerStats};

use std::collections::HashSet;
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};

use zenoh::bytes::Encoding;

use crate::codec::{self, CodecError};
use crate::msg::Message;

/// The Zenoh encoding of `T`: `application/cbor;skillbus.T/vN`.
pub fn encoding_of<T: Message>() -> Encoding {
    Encoding::APPLICATION_CBOR.with_schema(T::schema_id())
}

/// Decodes a received payload as `T`, checking its encoding. `expected` is `encoding_of::<T>()`,
/// precomputed by the caller so the common case is one comparison.
pub(crate) fn decode_payload<T: Message>(
    expected: &Encoding,
    got: &Encoding,
    payload: &zenoh::bytes::ZBytes,
) -> Result<T, CodecError> {
    let bytes = payload.to_bytes();
    if got == expected {
        return codec::decode_unchecked(&bytes);
    }
    let got = got.to_string();
    let schema = match got.split_once(';') {
        Some(("application/cbor", schema)) => Some(schema),
        Some((other, schema)) => {
            return Err(CodecError::WrongSchema {
                got: format!("{other};{schema}"),
                expected: T::schema_id(),
            });
        }
        None if got == "application/cbor" => None,
        None => {
            return Err(CodecError::WrongSchema {
                got,
                expected: T::schema_id(),
            });
        }
    };
    codec::decode(schema, &bytes)
}

/// Counts undecodable messages, and remembers which sources were already logged.
#[derive(Debug, Default)]
pub struct BadMessages {
    count: AtomicU64,
    logged: Mutex<HashSet<String>>,
}

impl BadMessages {
    /// Records one bad message from `source`; logs only the first one from each source.
    pub(crate) fn record(&self, source: &str, what: &str, error: &CodecError) {
        self.count.fetch_add(1, Ordering::Relaxed);
        let first = match self.logged.lock() {
            Ok(mut seen) => seen.insert(source.to_owned()),
            Err(_) => false,
        };
        if first {
            tracing::warn!(%source, "dropping undecodable {what} (further ones from this source are counted, not logged): {error}");
        }
    }

    /// Bad messages seen so far.
    pub fn total(&self) -> u64 {
        self.count.load(Ordering::Relaxed)
    }
}
