//! Typed publisher: encodes each message with its schema and puts it on one key.

use std::marker::PhantomData;
use std::sync::atomic::{AtomicUsize, Ordering};

use zenoh::Wait;
use zenoh::bytes::Encoding;
use zenoh::qos::CongestionControl;
use zenoh::sample::Locality;

use crate::msg::Message;
use crate::session::Bus;
use crate::{BusError, codec};

/// Publishes `T`s on one key expression. Dropping it undeclares it.
#[derive(Debug)]
pub struct Publisher<T> {
    inner: zenoh::pubsub::Publisher<'static>,
    key: String,
    /// Size of the last message, so the next buffer is allocated once at the right size.
    size_hint: AtomicUsize,
    _msg: PhantomData<fn(T)>,
}

impl<T: Message> Publisher<T> {
    /// Encodes and publishes `msg`.
    pub fn put(&self, msg: &T) -> Result<(), BusError> {
        let mut bytes = Vec::with_capacity(self.size_hint.load(Ordering::Relaxed));
        codec::encode_into(msg, &mut bytes)?;
        self.size_hint.store(bytes.len(), Ordering::Relaxed);
        self.inner.put(bytes).wait().map_err(|e| BusError::Publish {
            key: self.key.clone(),
            reason: e.to_string(),
        })
    }

    /// Whether any subscriber matches now (to skip encoding what nobody would receive).
    pub fn matched(&self) -> bool {
        self.inner
            .matching_status()
            .wait()
            .is_ok_and(|status| status.matching())
    }

    /// The key this publisher puts on.
    pub fn key(&self) -> &str {
        &self.key
    }
}

impl Bus {
    /// Declares a lossless publisher of `T` on `key` (reliable, blocks rather than drops when a
    /// subscriber falls behind).
    pub fn publisher<T: Message>(&self, key: String) -> Result<Publisher<T>, BusError> {
        self.publisher_with(key, CongestionControl::Block)
    }

    /// Declares a publisher that drops messages rather than block when the network is congested
    /// (for observers that must never slow the producer down).
    pub fn lossy_publisher<T: Message>(&self, key: String) -> Result<Publisher<T>, BusError> {
        self.publisher_with(key, CongestionControl::Drop)
    }

    fn publisher_with<T: Message>(
        &self,
        key: String,
        congestion: CongestionControl,
    ) -> Result<Publisher<T>, BusError> {
        let inner = self
            .session
            .declare_publisher(key.clone())
            .encoding(super::encoding_of::<T>())
            .congestion_control(congestion)
            .wait()
            .map_err(|e| BusError::Declare {
                what: "publisher",
                key: key.clone(),
                reason: e.to_string(),
            })?;
        Ok(Publisher {
            inner,
            key,
            size_hint: AtomicUsize::new(128),
            _msg: PhantomData,
        })
    }

    /// Publishes one message on `key` without declaring a publisher.
    pub fn put<T: Message>(&self, key: &str, msg: &T) -> Result<(), BusError> {
        let bytes = codec::encode(msg)?;
        self.session
            .put(key, bytes)
            .encoding(super::encoding_of::<T>())
            .congestion_control(CongestionControl::Block)
            .wait()
            .map_err(|e| BusError::Publish {
                key: key.to_owned(),
                reason: e.to_string(),
            })
    }

    /// Like [`Bus::put`], but only for subscribers of other sessions (not this one's own), e.g.
    /// a store passing a write on to its replicas without hearing it back.
    pub fn put_remote<T: Message>(&self, key: &str, msg: &T) -> Result<(), BusError> {
        let bytes = codec::encode(msg)?;
        self.session
            .put(key, bytes)
            .encoding(super::encoding_of::<T>())
            .congestion_control(CongestionControl::Block)
            .allowed_destination(Locality::Remote)
            .wait()
            .map_err(|e| BusError::Publish {
                key: key.to_owned(),
                reason: e.to_string(),
            })
    }

    /// Publishes a delete on `key` (for example, a retired skill).
    pub fn delete(&self, key: &str) -> Result<(), BusError> {
        self.session
            .delete(key)
            .wait()
            .map_err(|e| BusError::Publish {
                key: key.to_owned(),
                reason: e.to_string(),
            })
    }

    /// Publishes raw bytes with an arbitrary encoding (tests and foreign-client emulation).
    pub fn put_raw(&self, key: &str, bytes: Vec<u8>, encoding: Encoding) -> Result<(), BusError> {
        self.session
            .put(key, bytes)
            .encoding(encoding)
            .wait()
            .map_err(|e| BusError::Publish {
                key: key.to_owned(),
                reason: e.to_string(),
            })
    }
}
