//! Typed queries with timeouts and typed errors (timeout, no responder, remote error).

use std::marker::PhantomData;
use std::time::{Duration, Instant};

use zenoh::Wait;
use zenoh::bytes::Encoding;
use zenoh::handlers::FifoChannelHandler;
use zenoh::query::{ConsolidationMode, QueryTarget, Reply as ZReply};

use super::{decode_payload, encoding_of};
use crate::msg::Message;
use crate::session::Bus;
use crate::{BusError, codec};

/// One reply of a multi-reply query.
#[derive(Debug, Clone, PartialEq)]
pub struct Reply<T> {
    /// Key expression the reply was sent on.
    pub key: String,
    /// The decoded value, or the responder's (or decoder's) error message.
    pub result: Result<T, String>,
}

impl Bus {
    /// Sends a query without a body to `selector` (`key?params`) and returns the first reply.
    pub fn get<Resp: Message>(&self, selector: &str, timeout: Duration) -> Result<Resp, BusError> {
        let start = Instant::now();
        let handler = self.request(selector, None, timeout, QueryTarget::BestMatching)?;
        first_reply(&handler, selector, &encoding_of::<Resp>(), start, timeout)
    }

    /// [`get`](Self::get), asked again every 50 ms while nothing answers, for up to `wait` in
    /// all (each try times out after at most `timeout`): for a responder that may still be
    /// starting, or that this session has not discovered yet. After `wait` it is
    /// [`BusError::NoResponder`]; a remote or decoding error ends it at once.
    pub fn get_waiting<Resp: Message>(
        &self,
        selector: &str,
        wait: Duration,
        timeout: Duration,
    ) -> Result<Resp, BusError> {
        let deadline = Instant::now() + wait;
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            match self.get::<Resp>(selector, left.clamp(Duration::from_millis(50), timeout)) {
                Err(BusError::NoResponder { .. } | BusError::Timeout { .. })
                    if Instant::now() < deadline =>
                {
                    std::thread::sleep(Duration::from_millis(50).min(left));
                }
                Err(BusError::NoResponder { key } | BusError::Timeout { key, .. }) => {
                    return Err(BusError::NoResponder { key });
                }
                other => return other,
            }
        }
    }

    /// Sends `body` to `selector` and returns the first reply.
    pub fn query<Req: Message, Resp: Message>(
        &self,
        selector: &str,
        body: &Req,
        timeout: Duration,
    ) -> Result<Resp, BusError> {
        let start = Instant::now();
        let payload = (codec::encode(body)?, encoding_of::<Req>());
        let handler = self.request(selector, Some(payload), timeout, QueryTarget::BestMatching)?;
        first_reply(&handler, selector, &encoding_of::<Resp>(), start, timeout)
    }

    /// Sends raw `bytes` labelled `encoding` to `selector` and returns the first reply (tests
    /// and foreign-client emulation: a queryable must refuse what it cannot decode).
    pub fn query_raw<Resp: Message>(
        &self,
        selector: &str,
        bytes: Vec<u8>,
        encoding: Encoding,
        timeout: Duration,
    ) -> Result<Resp, BusError> {
        let start = Instant::now();
        let handler = self.request(
            selector,
            Some((bytes, encoding)),
            timeout,
            QueryTarget::BestMatching,
        )?;
        first_reply(&handler, selector, &encoding_of::<Resp>(), start, timeout)
    }

    /// Sends a query without a body to every matching queryable and returns all replies received
    /// before `timeout` (an empty list when nothing answers).
    pub fn get_all<Resp: Message>(
        &self,
        selector: &str,
        timeout: Duration,
    ) -> Result<Vec<Reply<Resp>>, BusError> {
        let handler = self.request(selector, None, timeout, QueryTarget::All)?;
        let expected = encoding_of::<Resp>();
        let mut replies = Vec::new();
        while let Ok(reply) = handler.recv() {
            replies.push(decode_reply(reply, &expected));
        }
        Ok(replies)
    }

    /// Sends a query (with an optional body) to every matching queryable and returns every
    /// reply received before `timeout`, without consolidation: replicas that answer on the same
    /// key all arrive, for the caller to reconcile. Returns as soon as every queryable has
    /// finished; an empty list when nothing answers.
    pub fn gather<Req: Message, Resp: Message>(
        &self,
        selector: &str,
        body: Option<&Req>,
        timeout: Duration,
    ) -> Result<Vec<Reply<Resp>>, BusError> {
        let payload = match body {
            Some(b) => Some((codec::encode(b)?, encoding_of::<Req>())),
            None => None,
        };
        let handler = self
            .session
            .get(selector)
            .target(QueryTarget::All)
            .consolidation(ConsolidationMode::None)
            .timeout(timeout)
            .express(true);
        let handler = match payload {
            Some((bytes, enc)) => handler.payload(bytes).encoding(enc).wait(),
            None => handler.wait(),
        }
        .map_err(|e| declare_error(selector, e))?;
        let expected = encoding_of::<Resp>();
        let mut replies = Vec::new();
        while let Ok(reply) = handler.recv() {
            replies.push(decode_reply(reply, &expected));
        }
        Ok(replies)
    }

    fn request(
        &self,
        selector: &str,
        payload: Option<(Vec<u8>, Encoding)>,
        timeout: Duration,
        target: QueryTarget,
    ) -> Result<Replies, BusError> {
        let builder = self
            .session
            .get(selector)
            .target(target)
            .timeout(timeout)
            .express(true);
        match payload {
            Some((bytes, enc)) => builder.payload(bytes).encoding(enc).wait(),
            None => builder.wait(),
        }
        .map_err(|e| declare_error(selector, e))
    }
}

type Replies = FifoChannelHandler<ZReply>;

fn declare_error(key: &str, e: impl std::fmt::Display) -> BusError {
    BusError::Declare {
        what: "query",
        key: key.to_owned(),
        reason: e.to_string(),
    }
}

/// Waits for the first successful reply and decodes it; returns as soon as it arrives.
/// Without one: the responder's error, a timeout, or "no responder" when the query was answered
/// (finalised empty) well before its timeout.
fn first_reply<Resp: Message>(
    handler: &Replies,
    key: &str,
    expected: &Encoding,
    start: Instant,
    timeout: Duration,
) -> Result<Resp, BusError> {
    let mut remote = None;
    while let Ok(reply) = handler.recv() {
        match reply.into_result() {
            Ok(sample) => {
                return decode_payload(expected, sample.encoding(), sample.payload()).map_err(
                    |source| BusError::Decode {
                        key: key.to_owned(),
                        source,
                    },
                );
            }
            Err(err) => {
                let message = String::from_utf8_lossy(&err.payload().to_bytes()).into_owned();
                if message != "Timeout" {
                    remote = Some(message);
                }
            }
        }
    }
    match remote {
        Some(message) => Err(BusError::Remote {
            key: key.to_owned(),
            message,
        }),
        None if start.elapsed() + Duration::from_millis(5) >= timeout => Err(BusError::Timeout {
            key: key.to_owned(),
            after: timeout,
        }),
        None => Err(BusError::NoResponder {
            key: key.to_owned(),
        }),
    }
}

fn decode_reply<Resp: Message>(reply: ZReply, expected: &Encoding) -> Reply<Resp> {
    match reply.into_result() {
        Ok(sample) => Reply {
            key: sample.key_expr().as_str().to_owned(),
            result: decode_payload(expected, sample.encoding(), sample.payload())
                .map_err(|e| e.to_string()),
        },
        Err(err) => Reply {
            key: String::new(),
            result: Err(String::from_utf8_lossy(&err.payload().to_bytes()).into_owned()),
        },
    }
}

/// A declared querier for repeated queries of one key (the hot path of a remote environment).
#[derive(Debug)]
pub struct Querier<Req, Resp> {
    inner: zenoh::query::Querier<'static>,
    key: String,
    timeout: Duration,
    request_encoding: Encoding,
    reply_encoding: Encoding,
    _msg: PhantomData<fn(Req) -> Resp>,
}

impl<Req: Message, Resp: Message> Querier<Req, Resp> {
    /// Sends `body` and waits for the first reply.
    pub fn call(&self, body: &Req) -> Result<Resp, BusError> {
        self.send(body)?.wait()
    }

    /// Sends `body` without waiting: the reply is [`Pending::wait`]'s. Several queries may be on
    /// the wire at once; a responder that answers in order (every `Bus::serve`) answers them in
    /// the order sent.
    pub fn send(&self, body: &Req) -> Result<Pending<Resp>, BusError> {
        let start = Instant::now();
        let bytes = codec::encode(body)?;
        let handler = self
            .inner
            .get()
            .payload(bytes)
            .encoding(self.request_encoding.clone())
            .wait()
            .map_err(|e| declare_error(&self.key, e))?;
        Ok(Pending {
            handler,
            key: self.key.clone(),
            encoding: self.reply_encoding.clone(),
            start,
            timeout: self.timeout,
            _msg: PhantomData,
        })
    }
}

/// A query on the wire, from [`Querier::send`].
#[derive(Debug)]
pub struct Pending<Resp> {
    handler: Replies,
    key: String,
    encoding: Encoding,
    start: Instant,
    timeout: Duration,
    _msg: PhantomData<fn() -> Resp>,
}

impl<Resp: Message> Pending<Resp> {
    /// Waits for the first reply (within the querier's timeout, counted from the send).
    pub fn wait(self) -> Result<Resp, BusError> {
        first_reply(
            &self.handler,
            &self.key,
            &self.encoding,
            self.start,
            self.timeout,
        )
    }
}

impl Bus {
    /// Declares a querier of `key` whose calls time out after `timeout`.
    pub fn querier<Req: Message, Resp: Message>(
        &self,
        key: String,
        timeout: Duration,
    ) -> Result<Querier<Req, Resp>, BusError> {
        let inner = self
            .session
            .declare_querier(key.clone())
            .timeout(timeout)
            // Request/response: never wait for a batch to fill.
            .express(true)
            .wait()
            .map_err(|e| BusError::Declare {
                what: "querier",
                key: key.clone(),
                reason: e.to_string(),
            })?;
        Ok(Querier {
            inner,
            key,
            timeout,
            request_encoding: encoding_of::<Req>(),
            reply_encoding: encoding_of::<Resp>(),
            _msg: PhantomData,
        })
    }
}
