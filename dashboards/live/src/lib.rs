//! skillbus-dash: a live web dashboard of a running skillbus namespace.
//!
//! * [`state`]: [`DashState`], the bounded model of processes, learning curves, worlds,
//!   skills and service answers, and the [`Event`]s that change it (no I/O);
//! * [`heatmap`]: a skill's initiation set over its environment's plane;
//! * [`feed`]: the bus into the state (subscriptions, presence, spec queries);
//! * [`server`]: the page and its server-sent events (axum);
//! * [`Dash`]: all of it started on a bus and a port.

pub mod feed;
pub mod heatmap;
pub mod server;
pub mod state;

use std::net::SocketAddr;
use std::sync::Arc;

use skillbus_bus::{Bus, BusError};

pub use server::Shared;
pub use state::{DashState, Event, Limits, Snapshot};

/// Why the dashboard could not start.
#[derive(Debug, thiserror::Error)]
pub enum DashError {
    #[error("cannot listen on {addr}: {source}")]
    Listen {
        addr: SocketAddr,
        #[source]
        source: std::io::Error,
    },
    #[error("cannot start the web server's runtime: {0}")]
    Runtime(std::io::Error),
    #[error(transparent)]
    Bus(#[from] BusError),
}

/// A running dashboard; dropping it stops the server and the subscriptions.
#[derive(Debug)]
pub struct Dash {
    addr: SocketAddr,
    shared: Arc<Shared>,
    _feed: feed::Feed,
    stop: Option<tokio::sync::oneshot::Sender<()>>,
    runtime: Option<tokio::runtime::Runtime>,
}

impl Dash {
    /// Listens on `addr` (port 0: any free port) and follows `bus`'s namespace.
    ///
    /// # Errors
    /// The address cannot be bound, or the subscriptions cannot be declared.
    pub fn start(bus: &Bus, addr: SocketAddr, limits: Limits) -> Result<Dash, DashError> {
        let runtime = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(2)
            .thread_name("dash-http")
            .enable_all()
            .build()
            .map_err(DashError::Runtime)?;
        let listener = runtime
            .block_on(tokio::net::TcpListener::bind(addr))
            .map_err(|source| DashError::Listen { addr, source })?;
        let addr = listener
            .local_addr()
            .map_err(|source| DashError::Listen { addr, source })?;
        let shared = Arc::new(Shared::new(DashState::new(
            bus.keys().namespace().as_str(),
            limits,
        )));
        let feed = feed::Feed::start(bus, shared.clone())?;
        let (stop, stopped) = tokio::sync::oneshot::channel::<()>();
        let app = server::router(shared.clone());
        runtime.spawn(async move {
            let served = axum::serve(listener, app)
                .with_graceful_shutdown(async {
                    let _ = stopped.await;
                })
                .await;
            if let Err(e) = served {
                tracing::warn!("dashboard server stopped: {e}");
            }
        });
        Ok(Dash {
            addr,
            shared,
            _feed: feed,
            stop: Some(stop),
            runtime: Some(runtime),
        })
    }

    /// The address the page is served on.
    pub fn addr(&self) -> SocketAddr {
        self.addr
    }

    /// The current state, as a page gets it first.
    pub fn snapshot(&self) -> Snapshot {
        self.shared
            .read(|s| Some(s.snapshot()))
            .unwrap_or_else(|| DashState::new("", Limits::default()).snapshot())
    }
}

impl Drop for Dash {
    fn drop(&mut self) {
        if let Some(stop) = self.stop.take() {
            let _ = stop.send(());
        }
        if let Some(rt) = self.runtime.take() {
            rt.shutdown_timeout(std::time::Duration::from_secs(1));
        }
    }
}
