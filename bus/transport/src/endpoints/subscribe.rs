//! Typed subscriber: decodes each sample, counts and logs what it cannot decode, keeps going.

use std::marker::PhantomData;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

use zenoh::Wait;
use zenoh::sample::SampleKind;

use super::{BadMessages, decode_payload, encoding_of};
use crate::BusError;
use crate::msg::Message;
use crate::session::Bus;

/// One received sample: a decoded put, or a delete. The key is borrowed for the callback.
#[derive(Debug, Clone, PartialEq)]
pub enum Update<'k, T> {
    Put { key: &'k str, value: T },
    Delete { key: &'k str },
}

/// A subscription. Dropping it undeclares it.
#[derive(Debug)]
pub struct Subscriber<T> {
    _inner: zenoh::pubsub::Subscriber<()>,
    bad: Arc<AtomicU64>,
    _msg: PhantomData<fn(T)>,
}

impl<T> Subscriber<T> {
    /// Samples on this subscription that could not be decoded.
    pub fn bad_messages(&self) -> u64 {
        self.bad.load(Ordering::Relaxed)
    }
}

impl Bus {
    /// Subscribes to `key` (may contain wildcards), calling `on_update` for every decodable sample.
    /// `on_update` runs on a Zenoh thread: keep it short, or hand the value to a channel.
    pub fn subscribe<T, F>(&self, key: String, on_update: F) -> Result<Subscriber<T>, BusError>
    where
        T: Message + Send + 'static,
        F: Fn(Update<'_, T>) + Send + Sync + 'static,
    {
        let expected = encoding_of::<T>();
        let bad = Arc::new(AtomicU64::new(0));
        let bus_bad: Arc<BadMessages> = self.bad.clone();
        let counter = bad.clone();
        let inner = self
            .session
            .declare_subscriber(key.clone())
            .callback(move |sample| {
                let key = sample.key_expr().as_str();
                if sample.kind() == SampleKind::Delete {
                    on_update(Update::Delete { key });
                    return;
                }
                match decode_payload::<T>(&expected, sample.encoding(), sample.payload()) {
                    Ok(value) => on_update(Update::Put { key, value }),
                    Err(e) => {
                        counter.fetch_add(1, Ordering::Relaxed);
                        let source = match sample.source_info() {
                            Some(info) => format!("{key} from {}", info.source_id().zid()),
                            None => key.to_owned(),
                        };
                        bus_bad.record(&source, T::SCHEMA, &e);
                    }
                }
            })
            .wait()
            .map_err(|e| BusError::Declare {
                what: "subscriber",
                key,
                reason: e.to_string(),
            })?;
        Ok(Subscriber {
            _inner: inner,
            bad,
            _msg: PhantomData,
        })
    }
}
