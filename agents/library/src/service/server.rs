//! `LibraryService`: a store on the bus. Opens the database, starts the writer, declares the
//! endpoints, then catches up with the other stores (at start and every `sync_interval`).

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::mpsc;
use std::thread::JoinHandle;
use std::time::Duration;

use skillbus_bus::msg::LibraryStats;
use skillbus_bus::presence::{PresenceEvent, PresenceWatcher};
use skillbus_bus::{Bus, BusError};

use super::catchup::{self, CatchUp};
use super::counters::Counters;
use super::endpoints::{self, Endpoints, Shared};
use super::writer::{self, Job, WriterConfig};
use crate::{LibraryError, Reader, Store};

/// How to run a store.
#[derive(Debug, Clone)]
pub struct ServiceConfig {
    pub db: PathBuf,
    /// Ask `sim/{env}/spec` for environments the store does not know yet.
    pub fetch_specs: bool,
    /// Timeout of spec and catch-up queries.
    pub query_timeout: Duration,
    /// Catch up with the other stores this often after the first time (`None`: only at start).
    pub sync_interval: Option<Duration>,
}

impl ServiceConfig {
    pub fn new(db: PathBuf) -> ServiceConfig {
        ServiceConfig {
            db,
            fetch_specs: true,
            query_timeout: Duration::from_secs(3),
            sync_interval: Some(Duration::from_secs(30)),
        }
    }
}

/// Pause after another store joins before catching up with it.
const JOIN_SETTLE: Duration = Duration::from_millis(300);

/// Why a store could not start.
#[derive(Debug, thiserror::Error)]
pub enum ServiceError {
    #[error(transparent)]
    Library(#[from] LibraryError),
    #[error(transparent)]
    Bus(#[from] BusError),
    #[error("cannot start the {0} thread: {1}")]
    Thread(&'static str, std::io::Error),
}

/// A running store. Dropping it (or [`LibraryService::shutdown`]) withdraws it from the bus,
/// lets the writer finish what it was given, and closes the database.
#[derive(Debug)]
pub struct LibraryService {
    endpoints: Option<Endpoints>,
    shared: Shared,
    writer: Option<JoinHandle<()>>,
    sync: Option<(mpsc::Sender<()>, JoinHandle<()>)>,
    presence: Option<PresenceWatcher>,
    first_sync: Option<mpsc::Receiver<Result<CatchUp, String>>>,
}

impl LibraryService {
    /// Opens the store and serves it on `bus`.
    pub fn start(bus: &Bus, config: ServiceConfig) -> Result<LibraryService, ServiceError> {
        let store = Store::open(&config.db)?;
        let reader = Arc::new(store.reader()?);
        let counters = Arc::new(Counters::default());
        let (jobs, rx) = mpsc::channel::<Job>();
        let wconfig = WriterConfig {
            fetch_specs: config.fetch_specs,
            spec_timeout: config.query_timeout,
        };
        let (wbus, wcounters) = (bus.clone(), counters.clone());
        let writer = std::thread::Builder::new()
            .name("library-writer".into())
            .spawn(move || writer::run(store, wbus, rx, wcounters, wconfig))
            .map_err(|e| ServiceError::Thread("writer", e))?;
        let shared = Shared {
            bus: bus.clone(),
            reader: reader.clone(),
            jobs: jobs.clone(),
            counters,
            started_ms: crate::now_ms(),
        };
        let endpoints = endpoints::declare(&shared)?;

        // Catch-up rounds: once the session has met its peers, then whenever another store
        // joins (so two stores that were apart exchange what each missed), and every
        // `sync_interval`. A closed channel stops the thread.
        let (wake_tx, wake_rx) = mpsc::channel::<()>();
        let wake = wake_tx.clone();
        let presence = bus.watch_presence(true, move |ev| {
            if let PresenceEvent::Joined { role, .. } = ev
                && role == "library"
            {
                let _ = wake.send(());
            }
        })?;
        let (first_tx, first_rx) = mpsc::channel();
        let (sbus, timeout, interval) = (bus.clone(), config.query_timeout, config.sync_interval);
        let sync = std::thread::Builder::new()
            .name("library-sync".into())
            .spawn(move || {
                sbus.settle(timeout);
                let first = catchup::run(&sbus, &reader, &jobs, timeout);
                match &first {
                    Ok(r) => tracing::info!(
                        "catch-up done: {} peer stores, {} new versions, {} retirements",
                        r.peers,
                        r.versions,
                        r.retirements
                    ),
                    Err(e) => tracing::warn!("catch-up failed: {e}"),
                }
                let _ = first_tx.send(first);
                let every = interval.unwrap_or(Duration::from_secs(86_400));
                loop {
                    match wake_rx.recv_timeout(every) {
                        Err(mpsc::RecvTimeoutError::Disconnected) => return,
                        Ok(()) => {
                            // A store joined: give its endpoints a moment to be declared, and
                            // take several joins as one.
                            std::thread::sleep(JOIN_SETTLE);
                            while wake_rx.try_recv().is_ok() {}
                        }
                        Err(mpsc::RecvTimeoutError::Timeout) => {}
                    }
                    if let Err(e) = catchup::run(&sbus, &reader, &jobs, timeout) {
                        tracing::warn!("catch-up failed: {e}");
                    }
                }
            })
            .map_err(|e| ServiceError::Thread("sync", e))?;
        Ok(LibraryService {
            endpoints: Some(endpoints),
            shared,
            writer: Some(writer),
            sync: Some((wake_tx, sync)),
            presence: Some(presence),
            first_sync: Some(first_rx),
        })
    }

    /// This store's id.
    pub fn store_id(&self) -> &str {
        self.shared.reader.store_id()
    }

    /// The store's read side.
    pub fn reader(&self) -> &Reader {
        &self.shared.reader
    }

    /// Waits (up to `timeout`) for the catch-up that runs at start; `None` if it has not
    /// finished by then (or was already waited for).
    pub fn wait_first_sync(&mut self, timeout: Duration) -> Option<Result<CatchUp, String>> {
        let rx = self.first_sync.take()?;
        rx.recv_timeout(timeout).ok()
    }

    /// What the store holds and has refused.
    pub fn stats(&self) -> Result<LibraryStats, LibraryError> {
        let mut st = self.shared.reader.stats()?;
        st.rejected = self
            .shared
            .counters
            .rejected(self.shared.bus.bad_messages());
        st.duplicates = self.shared.counters.duplicates();
        st.started_ms = self.shared.started_ms;
        Ok(st)
    }

    /// Withdraws the store from the bus and waits for the writer to finish its queue.
    pub fn shutdown(mut self) {
        self.stop();
    }

    fn stop(&mut self) {
        // Undeclare first, so nothing new arrives, then let the queue drain.
        self.endpoints = None;
        if let Some((wake, handle)) = self.sync.take() {
            // The watcher holds the other sender: drop it so the channel closes.
            self.presence = None;
            drop(wake);
            let _ = handle.join();
        }
        if let Some(w) = self.writer.take() {
            let _ = self.shared.jobs.send(Job::Stop);
            let _ = w.join();
        }
    }
}

impl Drop for LibraryService {
    fn drop(&mut self) {
        self.stop();
    }
}
