//! `SelectionService`: abstraction selection on the bus. One queryable on `abstraction/select`
//! (declared complete, so a query reaches one service) hands each request to a worker thread
//! that owns the sessions, computes, and replies; counters say what was answered and refused.

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use skillbus_bus::endpoints::{Queryable, Responder};
use skillbus_bus::msg::{SelectionReply, SelectionRequest};
use skillbus_bus::{Bus, BusError};

use super::handler::Handler;
use super::sessions::Sessions;

/// How to run a selection service.
#[derive(Debug, Clone)]
pub struct ServiceConfig {
    /// The name the service answers as (in every reply's `service`).
    pub name: String,
    /// A session unused for this long is dropped.
    pub idle_timeout: Duration,
    /// At most this many sessions are open at once.
    pub max_sessions: usize,
    /// Timeout of the `sim/{env}/spec` queries for env libraries.
    pub spec_timeout: Duration,
}

impl ServiceConfig {
    /// Ten-minute idle timeout, 64 sessions, 3 s spec queries.
    pub fn new(name: impl Into<String>) -> ServiceConfig {
        ServiceConfig {
            name: name.into(),
            idle_timeout: Duration::from_secs(600),
            max_sessions: 64,
            spec_timeout: Duration::from_secs(3),
        }
    }
}

/// Why a service could not start.
#[derive(Debug, thiserror::Error)]
pub enum ServiceError {
    #[error(transparent)]
    Bus(#[from] BusError),
    #[error("cannot start the selection worker thread: {0}")]
    Thread(std::io::Error),
}

/// What a service has done so far.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ServiceStats {
    /// Decoded requests, of which `answered` got a selection and `refused` an error.
    pub requests: u64,
    pub answered: u64,
    pub refused: u64,
    /// Request bodies that could not be decoded (answered with an error by the bus).
    pub undecodable: u64,
    pub sessions_open: u64,
    pub sessions_opened: u64,
    pub sessions_expired: u64,
}

#[derive(Debug, Default)]
struct Counters {
    requests: AtomicU64,
    answered: AtomicU64,
    refused: AtomicU64,
    sessions_open: AtomicU64,
    sessions_opened: AtomicU64,
    sessions_expired: AtomicU64,
}

type Job = (SelectionRequest, Responder<SelectionReply>);

/// A running service. Dropping it (or [`SelectionService::shutdown`]) withdraws it from the
/// bus and lets the worker finish the requests it was given.
#[derive(Debug)]
pub struct SelectionService {
    queryable: Option<Queryable<SelectionRequest, SelectionReply>>,
    jobs: Option<mpsc::Sender<Job>>,
    worker: Option<JoinHandle<()>>,
    counters: Arc<Counters>,
    name: String,
}

const SHUTTING_DOWN: &str = "the abstraction-selection service is shutting down";

impl SelectionService {
    /// Serves `abstraction/select` on `bus`.
    pub fn start(bus: &Bus, config: ServiceConfig) -> Result<SelectionService, ServiceError> {
        let counters = Arc::new(Counters::default());
        let (jobs, rx) = mpsc::channel::<Job>();
        let mut handler = Handler::new(
            config.name.clone(),
            Sessions::new(config.idle_timeout, config.max_sessions),
            bus.clone(),
            config.spec_timeout,
        );
        let c = counters.clone();
        let worker = std::thread::Builder::new()
            .name("abstraction-select".into())
            .spawn(move || {
                for (req, responder) in rx {
                    c.requests.fetch_add(1, Ordering::Relaxed);
                    match handler.handle(req, Instant::now()) {
                        Ok(reply) => {
                            c.answered.fetch_add(1, Ordering::Relaxed);
                            tracing::info!(
                                "session {}: {} trajectories, chose {} (confidence {:.3})",
                                reply.session.as_deref().unwrap_or("-"),
                                reply.trajectories,
                                reply.chosen_score().map_or("?", |s| s.name.as_str()),
                                reply.confidence
                            );
                            responder.reply(&reply);
                        }
                        Err(reason) => {
                            c.refused.fetch_add(1, Ordering::Relaxed);
                            tracing::debug!("refused a selection request: {reason}");
                            responder.reply_err(&reason);
                        }
                    }
                    let s = &handler.sessions;
                    c.sessions_opened.store(s.opened(), Ordering::Relaxed);
                    c.sessions_open.store(s.len() as u64, Ordering::Relaxed);
                    c.sessions_expired.store(s.expired(), Ordering::Relaxed);
                }
            })
            .map_err(ServiceError::Thread)?;
        let tx = jobs.clone();
        let queryable = bus.serve_deferred::<SelectionRequest, SelectionReply, _>(
            bus.keys().abstraction_select(),
            true,
            move |req, responder| match req.body {
                Some(body) => {
                    if let Err(mpsc::SendError((_, r))) = tx.send((body, responder)) {
                        r.reply_err(SHUTTING_DOWN);
                    }
                }
                None => responder.reply_err("abstraction/select takes a SelectionRequest body"),
            },
        )?;
        Ok(SelectionService {
            queryable: Some(queryable),
            jobs: Some(jobs),
            worker: Some(worker),
            counters,
            name: config.name,
        })
    }

    /// The name the service answers as.
    pub fn name(&self) -> &str {
        &self.name
    }

    pub fn stats(&self) -> ServiceStats {
        let c = &self.counters;
        let load = |a: &AtomicU64| a.load(Ordering::Relaxed);
        ServiceStats {
            requests: load(&c.requests),
            answered: load(&c.answered),
            refused: load(&c.refused),
            undecodable: self.queryable.as_ref().map_or(0, |q| q.bad_requests()),
            sessions_open: load(&c.sessions_open),
            sessions_opened: load(&c.sessions_opened),
            sessions_expired: load(&c.sessions_expired),
        }
    }

    /// Withdraws the service and waits for the worker to finish its queue.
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

impl Drop for SelectionService {
    fn drop(&mut self) {
        self.stop();
    }
}
