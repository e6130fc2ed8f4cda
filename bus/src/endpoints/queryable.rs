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
                let answer = handler(request)
                    .and_then(|resp| codec::encode(&resp).map_err(|e| e.to_string()));
                let sent = match answer {
                    Ok(bytes) => match &own_key {
                        Some(k) => query.reply(k.as_str(), bytes),
                        None => query.reply(query.key_expr().clone(), bytes),
                    }
                    .encoding(reply_encoding.clone())
                    .express(true)
                    .wait(),
                    Err(message) => {
                        reply_error(&query, &message);
                        Ok(())
                    }
                };
                if let Err(e) = sent {
                    tracing::warn!(key = %query.key_expr(), "cannot send reply: {e}");
                }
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

fn reply_error(query: &zenoh::query::Query, message: &str) {
    if let Err(e) = query
        .reply_err(message.to_owned())
        .encoding(Encoding::TEXT_PLAIN)
        .wait()
    {
        tracing::warn!(key = %query.key_expr(), "cannot send error reply: {e}");
    }
}
