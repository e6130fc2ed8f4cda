//! A queryable whose requests are answered, in arrival order, by one worker thread: the Zenoh
//! callback only decodes and hands over, so a slow computation never blocks the session's
//! threads, and the handler may itself query the bus. Counters say what was answered and
//! refused; the services of the algorithms (`abstraction/select`, `cst/segment`) are built on it.

use std::marker::PhantomData;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc;
use std::thread::JoinHandle;

use super::queryable::{Queryable, Responder};
use crate::error::BusError;
use crate::msg::Message;
use crate::session::Bus;

/// What a worker queryable has done so far.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct WorkerStats {
    /// Decoded requests, of which `answered` got a reply and `refused` an error.
    pub requests: u64,
    pub answered: u64,
    pub refused: u64,
    /// Request bodies that could not be decoded (answered with an error by the bus).
    pub undecodable: u64,
}

#[derive(Debug, Default)]
struct Counters {
    requests: AtomicU64,
    answered: AtomicU64,
    refused: AtomicU64,
}

type Job<Req, Resp> = (Req, Responder<Resp>);

/// A running worker queryable; dropping it undeclares the queryable and lets the worker
/// finish its queue.
#[derive(Debug)]
pub struct WorkerQueryable<Req: Message, Resp: Message> {
    queryable: Option<Queryable<Req, Resp>>,
    jobs: Option<mpsc::Sender<Job<Req, Resp>>>,
    worker: Option<JoinHandle<()>>,
    counters: Arc<Counters>,
    _msg: PhantomData<fn(Req) -> Resp>,
}

impl Bus {
    /// Answers `key` (declared complete, so a query reaches one server) on a worker thread
    /// named `thread`: `handler` gets each decoded request body and returns the reply or the
    /// refusal text sent back as an error reply. A query without a body is refused here.
    ///
    /// # Errors
    /// The queryable cannot be declared or the thread not started.
    pub fn serve_on_worker<Req, Resp, H>(
        &self,
        key: String,
        thread: &str,
        mut handler: H,
    ) -> Result<WorkerQueryable<Req, Resp>, BusError>
    where
        Req: Message + Send + 'static,
        Resp: Message + Send + 'static,
        H: FnMut(Req) -> Result<Resp, String> + Send + 'static,
    {
        let counters = Arc::new(Counters::default());
        let (jobs, rx) = mpsc::channel::<Job<Req, Resp>>();
        let c = counters.clone();
        let worker = std::thread::Builder::new()
            .name(thread.to_owned())
            .spawn(move || {
                for (req, responder) in rx {
                    c.requests.fetch_add(1, Ordering::Relaxed);
                    match handler(req) {
                        Ok(reply) => {
                            c.answered.fetch_add(1, Ordering::Relaxed);
                            responder.reply(&reply);
                        }
                        Err(reason) => {
                            c.refused.fetch_add(1, Ordering::Relaxed);
                            tracing::debug!("refused a request on {}: {reason}", responder.key());
                            responder.reply_err(&reason);
                        }
                    }
                }
            })
            .map_err(|e| BusError::Thread {
                name: thread.to_owned(),
                reason: e.to_string(),
            })?;
        let tx = jobs.clone();
        let name = Req::SCHEMA.strip_prefix("skillbus.").unwrap_or(Req::SCHEMA);
        let what = format!("{key} takes a {name} body");
        let queryable =
            self.serve_deferred::<Req, Resp, _>(key, true, move |req, responder| match req.body {
                Some(body) => {
                    if let Err(mpsc::SendError((_, r))) = tx.send((body, responder)) {
                        r.reply_err("the service is shutting down");
                    }
                }
                None => responder.reply_err(&what),
            })?;
        Ok(WorkerQueryable {
            queryable: Some(queryable),
            jobs: Some(jobs),
            worker: Some(worker),
            counters,
            _msg: PhantomData,
        })
    }
}

impl<Req: Message, Resp: Message> WorkerQueryable<Req, Resp> {
    pub fn stats(&self) -> WorkerStats {
        let c = &self.counters;
        WorkerStats {
            requests: c.requests.load(Ordering::Relaxed),
            answered: c.answered.load(Ordering::Relaxed),
            refused: c.refused.load(Ordering::Relaxed),
            undecodable: self.queryable.as_ref().map_or(0, |q| q.bad_requests()),
        }
    }

    /// Undeclares the queryable and waits for the worker to finish its queue.
    pub fn shutdown(mut self) {
        self.stop();
    }

    fn stop(&mut self) {
        // Undeclare first (the queryable holds a sender), then close the queue.
        self.queryable = None;
        self.jobs = None;
        if let Some(w) = self.worker.take() {
            let _ = w.join();
        }
    }
}

impl<Req: Message, Resp: Message> Drop for WorkerQueryable<Req, Resp> {
    fn drop(&mut self) {
        self.stop();
    }
}
