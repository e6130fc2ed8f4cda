//! `CstService`: `cst/segment` on the bus. The queryable hands each request to a worker thread
//! that segments and replies; counters say what was answered and refused; undecodable bodies
//! are answered with an error by the bus layer and counted.

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc;
use std::thread::JoinHandle;
use std::time::Duration;

use skillbus_bus::endpoints::{Queryable, Responder};
use skillbus_bus::msg::{SegmentReply, SegmentRequest};
use skillbus_bus::{Bus, BusError};

use super::handler::Handler;

/// How to run the service.
#[derive(Debug, Clone)]
pub struct ServiceConfig {
    /// The name the service answers as (in every reply and skill provenance).
    pub name: String,
    /// Timeout of the `sim/{env}/spec` queries for env libraries.
    pub spec_timeout: Duration,
}

impl ServiceConfig {
    /// 3 s spec queries.
    pub fn new(name: impl Into<String>) -> ServiceConfig {
        ServiceConfig {
            name: name.into(),
            spec_timeout: Duration::from_secs(3),
        }
    }
}

/// Why a service could not start.
#[derive(Debug, thiserror::Error)]
pub enum ServiceError {
    #[error(transparent)]
    Bus(#[from] BusError),
    #[error("cannot start the CST worker thread: {0}")]
    Thread(std::io::Error),
}

/// What the service has done so far.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ServiceStats {
    pub requests: u64,
    pub answered: u64,
    pub refused: u64,
    /// Request bodies that could not be decoded.
    pub undecodable: u64,
}

#[derive(Debug, Default)]
struct Counters {
    requests: AtomicU64,
    answered: AtomicU64,
    refused: AtomicU64,
}

type Job = (SegmentRequest, Responder<SegmentReply>);

/// A running service; dropping it withdraws it and lets the worker finish its queue.
#[derive(Debug)]
pub struct CstService {
    queryable: Option<Queryable<SegmentRequest, SegmentReply>>,
    jobs: Option<mpsc::Sender<Job>>,
    worker: Option<JoinHandle<()>>,
    counters: Arc<Counters>,
    name: String,
}

impl CstService {
    /// Serves `cst/segment` on `bus`.
    ///
    /// # Errors
    /// The queryable cannot be declared or the worker not started.
    pub fn start(bus: &Bus, config: ServiceConfig) -> Result<CstService, ServiceError> {
        let counters = Arc::new(Counters::default());
        let (jobs, rx) = mpsc::channel::<Job>();
        let mut handler = Handler::new(config.name.clone(), bus.clone(), config.spec_timeout);
        let c = counters.clone();
        let worker = std::thread::Builder::new()
            .name("cst-segment".into())
            .spawn(move || {
                for (req, responder) in rx {
                    c.requests.fetch_add(1, Ordering::Relaxed);
                    match handler.handle(&req) {
                        Ok(reply) => {
                            c.answered.fetch_add(1, Ordering::Relaxed);
                            responder.reply(&reply);
                        }
                        Err(reason) => {
                            c.refused.fetch_add(1, Ordering::Relaxed);
                            tracing::debug!("refused a segment request: {reason}");
                            responder.reply_err(&reason);
                        }
                    }
                }
            })
            .map_err(ServiceError::Thread)?;
        let tx = jobs.clone();
        let queryable = bus.serve_deferred::<SegmentRequest, SegmentReply, _>(
            bus.keys().cst_segment(),
            true,
            move |req, responder| match req.body {
                Some(body) => {
                    if let Err(mpsc::SendError((_, r))) = tx.send((body, responder)) {
                        r.reply_err("the CST service is shutting down");
                    }
                }
                None => responder.reply_err("cst/segment takes a SegmentRequest body"),
            },
        )?;
        Ok(CstService {
            queryable: Some(queryable),
            jobs: Some(jobs),
            worker: Some(worker),
            counters,
            name: config.name,
        })
    }

    pub fn name(&self) -> &str {
        &self.name
    }

    pub fn stats(&self) -> ServiceStats {
        let c = &self.counters;
        ServiceStats {
            requests: c.requests.load(Ordering::Relaxed),
            answered: c.answered.load(Ordering::Relaxed),
            refused: c.refused.load(Ordering::Relaxed),
            undecodable: self.queryable.as_ref().map_or(0, |q| q.bad_requests()),
        }
    }

    /// Withdraws the service and waits for the worker to finish its queue.
    pub fn shutdown(mut self) {
        self.stop();
    }

    fn stop(&mut self) {
        self.queryable = None;
        self.jobs = None;
        if let Some(w) = self.worker.take() {
            let _ = w.join();
        }
    }
}

impl Drop for CstService {
    fn drop(&mut self) {
        self.stop();
    }
}
