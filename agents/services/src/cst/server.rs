//! `CstService`: `cst/segment` on the bus, a `bus::endpoints::WorkerQueryable` whose worker
//! thread segments and replies; counters say what was answered and refused; undecodable bodies
//! are answered with an error by the bus layer and counted.

use std::time::Duration;

use skillbus_bus::endpoints::{WorkerQueryable, WorkerStats};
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
pub type ServiceStats = WorkerStats;

/// A running service; dropping it withdraws it and lets the worker finish its queue.
#[derive(Debug)]
pub struct CstService {
    worker: WorkerQueryable<SegmentRequest, SegmentReply>,
    name: String,
}

impl CstService {
    /// Serves `cst/segment` on `bus`.
    ///
    /// # Errors
    /// The queryable cannot be declared or the worker not started.
    pub fn start(bus: &Bus, config: ServiceConfig) -> Result<CstService, ServiceError> {
        let mut handler = Handler::new(config.name.clone(), bus.clone(), config.spec_timeout);
        let (answers, b) = (bus.keys().answers("cst", &config.name), bus.clone());
        let worker = bus.serve_on_worker(
            bus.keys().cst_segment(),
            "cst-segment",
            move |req: SegmentRequest| {
                let result = handler.handle(&req);
                if let Ok(reply) = &result
                    && let Err(e) = b.put(&answers, reply)
                {
                    tracing::warn!("cannot publish the answer on {answers}: {e}");
                }
                result
            },
        )?;
        Ok(CstService {
            worker,
            name: config.name,
        })
    }

    pub fn name(&self) -> &str {
        &self.name
    }

    pub fn stats(&self) -> ServiceStats {
        self.worker.stats()
    }

    /// Withdraws the service and waits for the worker to finish its queue.
    pub fn shutdown(self) {
        self.worker.shutdown();
    }
}
