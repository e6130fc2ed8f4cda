//! `SelectionService`: abstraction selection on the bus. One queryable on `abstraction/select`
//! (declared complete, so a query reaches one service) on a `bus::endpoints::WorkerQueryable`:
//! its worker thread owns the sessions, computes, and replies; counters say what was answered
//! and refused, and how many sessions are open.

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

use skillbus_bus::endpoints::WorkerQueryable;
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
struct SessionCounters {
    open: AtomicU64,
    opened: AtomicU64,
    expired: AtomicU64,
}

/// A running service. Dropping it (or [`SelectionService::shutdown`]) withdraws it from the
/// bus and lets the worker finish the requests it was given.
#[derive(Debug)]
pub struct SelectionService {
    worker: WorkerQueryable<SelectionRequest, SelectionReply>,
    sessions: Arc<SessionCounters>,
    name: String,
}

impl SelectionService {
    /// Serves `abstraction/select` on `bus`.
    ///
    /// # Errors
    /// The queryable cannot be declared or the worker not started.
    pub fn start(bus: &Bus, config: ServiceConfig) -> Result<SelectionService, ServiceError> {
        let sessions = Arc::new(SessionCounters::default());
        let mut handler = Handler::new(
            config.name.clone(),
            Sessions::new(config.idle_timeout, config.max_sessions),
            bus.clone(),
            config.spec_timeout,
        );
        let c = sessions.clone();
        let (answers, b) = (bus.keys().answers("abstraction", &config.name), bus.clone());
        let worker = bus.serve_on_worker(
            bus.keys().abstraction_select(),
            "abstraction-select",
            move |req: SelectionRequest| {
                let result = handler.handle(req, Instant::now());
                if let Ok(reply) = &result {
                    tracing::info!(
                        "session {}: {} trajectories, chose {} (confidence {:.3})",
                        reply.session.as_deref().unwrap_or("-"),
                        reply.trajectories,
                        reply.chosen_score().map_or("?", |s| s.name.as_str()),
                        reply.confidence
                    );
                    if let Err(e) = b.put(&answers, reply) {
                        tracing::warn!("cannot publish the answer on {answers}: {e}");
                    }
                }
                let s = &handler.sessions;
                c.opened.store(s.opened(), Ordering::Relaxed);
                c.open.store(s.len() as u64, Ordering::Relaxed);
                c.expired.store(s.expired(), Ordering::Relaxed);
                result
            },
        )?;
        Ok(SelectionService {
            worker,
            sessions,
            name: config.name,
        })
    }

    /// The name the service answers as.
    pub fn name(&self) -> &str {
        &self.name
    }

    pub fn stats(&self) -> ServiceStats {
        let w = self.worker.stats();
        let load = |a: &AtomicU64| a.load(Ordering::Relaxed);
        ServiceStats {
            requests: w.requests,
            answered: w.answered,
            refused: w.refused,
            undecodable: w.undecodable,
            sessions_open: load(&self.sessions.open),
            sessions_opened: load(&self.sessions.opened),
            sessions_expired: load(&self.sessions.expired),
        }
    }

    /// Withdraws the service and waits for the worker to finish its queue.
    pub fn shutdown(self) {
        self.worker.shutdown();
    }
}
