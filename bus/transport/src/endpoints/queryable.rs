//! Typed queryable: decodes the request body, calls the handler, replies with its answer or its
//! error message.

use std::marker::PhantomData;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

use zenoh::Wait;
use zenoh::bytes::Encoding;

use super::{BadMessages, decode_payload, encoding_of};
use crate::msg::Message;
use crate::session::Bus;
use crate::{BusError, codec};

/// A query as the handler sees it.
#[derive(Debug, Clone, PartialEq)]
pub struct Request<T> {
    /// The key expression the query was sent on.
    pub key: String,
    /// Selector parameters (`a=1;b=2`), undecoded.
    pub parameters: String,
    /// The decoded body, if the query carried one.
    pub body: Option<T>,
}

impl<T> Request<T> {
    /// The value of parameter `name`, if present.
    pub fn param(&self, name: &str) -> Option<&str> {
        self.parameters.split(';').find_map(|kv| {
            let (k, v) = kv.split_once('=').unwrap_or((kv, ""));
            (k == name).then_some(v)
        })
    }
}

/// A declared queryable. Dropping it undeclares it.
#[derive(Debug)]
pub struct Queryable<Req, Resp> {
    _inner: zenoh::query::Queryable<()>,
    bad: Arc<AtomicU64>,
    _msg: PhantomData<fn(Req) -> Resp>,
}

impl<Req, Resp> Queryable<Req, Resp> {
    /// Queries whose body could not be decoded.
    pub fn bad_requests(&self) -> u64 {
        self.bad.load(Ordering::Relaxed)
    }
}

impl Bus {
    /// Answers queries on `key` with `handler`. An `Err(message)` from the handler, or a body
    /// that cannot be decoded as `Req`, is sent back as an error reply with that message.
    pub fn serve<Req, Resp, F>(
        &self,
        key: String,
        handler: F,
    ) -> Result<Queryable<Req, Resp>, BusError>
    where
        Req: Message + Send + 'static,
        Resp: Message + 'static,
        F: Fn(Request<Req>) -> Result<Resp, String> + Send + Sync + 'static,
    {
        self.serve_with(key, false, handler)
    }

    /// Like [`Bus::serve`], declared `complete`: it answers for the whole key space it covers,
    /// so queries for "everything" need not wait for other sources.
    pub fn serve_complete<Req, Resp, F>(
        &self,
        key: String,
        handler: F,
    ) -> Result<Queryable<Req, Resp>, BusError>
    where
        Req: Message + Send + 'static,
        Resp: Message + 'static,
        F: Fn(Request<Req>) -> Result<Resp, String> + Send + Sync + 'static,
    {
        self.serve_with(key, true, handler)
    }

    fn serve_with<Req, Resp, F>(
        &self,
        key: String,
        complete: bool,
        handler: F,
    ) -> Result<Queryable<Req, Resp>, BusError>
    where
        Req: Message + Send + 'static,
        Resp: Message + 'static,
        F: Fn(Request<Req>) -> Result<Resp, String> + Send + Sync + 'static,
    {
        self.serve_deferred(
            key,
            complete,
            move |request, responder: Responder<Resp>| match handler(request) {
                Ok(resp) => responder.reply(&resp),
                Err(message) => responder.reply_err(&message),
            },
        )
    }

    /// Answers queries on `key` later: `handler` gets each decoded request with a [`Responder`]
    /// it may keep (send to another thread) and reply through once the answer is ready, e.g.
    /// after a database commit. The query stays open until the responder replies or is
    /// dropped. A body that cannot be decoded as `Req` is answered with an error here and
    /// counted; `complete` declares the queryable complete for its key space.
    pub fn serve_deferred<Req, Resp, F>(
        &self,
        key: String,
        complete: bool,
        handler: F,
    ) -> Result<Queryable<Req, Resp>, BusError>
    where
        Req: Message + Send + 'static,
        Resp: Message + 'static,
        F: Fn(Request<Req>, Responder<Resp>) + Send + Sync + 'static,
    {
        let expected = encoding_of::<Req>();
        let reply_encoding = encoding_of::<Resp>();
        let bad = Arc::new(AtomicU64::new(0));
        let counter = bad.clone();
        let bus_bad: Arc<BadMessages> = self.bad.clone();
        // Reply on our own key when it is concrete, so a wildcard query (`alive/**`) learns
        // which key answered; a wildcard queryable replies on the query's key.
        let own_key = (!key.contains('*')).then(|| key.clone());
        let inner = self
            .session
            .declare_queryable(key.clone())
            .complete(complete)
            .callback(move |query| {
                let qkey = query.key_expr().as_str().to_owned();
                let body = match (query.payload(), query.encoding()) {
                    (Some(payload), Some(enc)) => {
                        match decode_payload::<Req>(&expected, enc, payload) {
                            Ok(body) => Some(body),
                            Err(e) => {
                                counter.fetch_add(1, Ordering::Relaxed);
                                bus_bad.record(&qkey, Req::SCHEMA, &e);
                                reply_error(&query, &format!("invalid request: {e}"));
                                return;
                            }
                        }
                    }
                    _ => None,
                };
                let request = Request {
                    key: qkey,
                    parameters: query.parameters().as_str().to_owned(),
                    body,
                };
                let responder = Responder {
                    query,
                    own_key: own_key.clone(),
                    encoding: reply_encoding.clone(),
                    _msg: PhantomData,
                };
                handler(request, responder);
            })
            .wait()
            .map_err(|e| BusError::Declare {
                what: "queryable",
                key,
                reason: e.to_string(),
            })?;
        Ok(Queryable {
            _inner: inner,
            bad,
            _msg: PhantomData,
        })
    }
}

/// The answering side of one query (see [`Bus::serve_deferred`]). Replying consumes it;
/// dropping it unanswered finishes the query without a reply.
#[derive(Debug)]
pub struct Responder<Resp> {
    query: zenoh::query::Query,
    own_key: Option<String>,
    encoding: Encoding,
    _msg: PhantomData<fn(Resp)>,
}

impl<Resp: Message> Responder<Resp> {
    /// Sends `resp` as the reply.
    pub fn reply(self, resp: &Resp) {
        let bytes = match codec::encode(resp) {
            Ok(bytes) => bytes,
            Err(e) => return self.reply_err(&e.to_string()),
        };
        let query = &self.query;
        let sent = match &self.own_key {
            Some(k) => query.reply(k.as_str(), bytes),
            None => query.reply(query.key_expr().clone(), bytes),
        }
        .encoding(self.encoding.clone())
        .express(true)
        .wait();
        if let Err(e) = sent {
            tracing::warn!(key = %query.key_expr(), "cannot send reply: {e}");
        }
    }

    /// Sends an error reply (`text/plain`) with `message`.
    pub fn reply_err(self, message: &str) {
        reply_error(&self.query, message);
    }

    /// The key expression the query was sent on.
    pub fn key(&self) -> &str {
        self.query.key_expr().as_str()
    }
}

fn reply_error(query: &zenoh::query::Query, message: &str) {
    if let Err(e) = query
        .reply_err(message.to_owned())
        .encoding(Encoding::TEXT_PLAIN)
        .wait()
    {
        tracing::warn!(key = %query.key_expr(), "cannot send error reply: {e}");
    }
}
