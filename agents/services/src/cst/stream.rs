//! Streaming mode: every trajectory published under `trajectories/**` is segmented and merged
//! into its environment's skill tree (one tree per env, each new trajectory biased towards the
//! earlier changepoints), and every skill of that tree is then published on `skills/{id}` as a
//! new version (merging changes the fits and every initiation set's negatives). Trajectories
//! that cannot be used are counted and logged, never fatal; one whose id the env's tree already
//! holds is ignored (so a publisher may repeat until it is heard).

use std::collections::HashMap;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc;
use std::thread::JoinHandle;
use std::time::Duration;

use skillbus_bus::endpoints::{Subscriber, Update};
use skillbus_bus::keys::Name;
use skillbus_bus::msg::{ModelLibrary, SegmentParams, Trajectory};
use skillbus_bus::{Bus, BusError};

use super::handler::{Handler, SegmentSetup, unix_ms};
use super::server::ServiceError;

/// How to stream.
#[derive(Debug, Clone)]
pub struct StreamConfig {
    /// Service name: skill ids are `{name}-{env}-n{node}`.
    pub name: String,
    /// The models of every env; `None`: each env's spec (`sim/{env}/spec`).
    pub library: Option<Vec<skillbus_bus::msg::Abstraction>>,
    pub params: SegmentParams,
    pub spec_timeout: Duration,
}

/// What the streamer has done.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct StreamStats {
    pub received: u64,
    /// Trajectories merged into a tree.
    pub merged: u64,
    /// Trajectories refused (malformed, unknown env, failed segmentation).
    pub refused: u64,
    /// Trajectories whose id the env's tree already holds (ignored: publishers may repeat).
    pub duplicates: u64,
    /// Samples under `trajectories/**` that were not decodable trajectories.
    pub undecodable: u64,
    /// Skill versions published.
    pub published: u64,
}

#[derive(Debug, Default)]
struct Counters {
    received: AtomicU64,
    merged: AtomicU64,
    refused: AtomicU64,
    duplicates: AtomicU64,
    published: AtomicU64,
}

/// A running streamer; dropping it unsubscribes and lets the worker finish its queue.
#[derive(Debug)]
pub struct Streamer {
    subscriber: Option<Subscriber<Trajectory>>,
    worker: Option<JoinHandle<()>>,
    counters: Arc<Counters>,
}

impl Streamer {
    /// Subscribes to `trajectories/**` on `bus`.
    ///
    /// # Errors
    /// The subscriber cannot be declared or the worker not started.
    pub fn start(bus: &Bus, config: StreamConfig) -> Result<Streamer, ServiceError> {
        let counters = Arc::new(Counters::default());
        let (tx, rx) = mpsc::channel::<Trajectory>();
        let c = counters.clone();
        let b = bus.clone();
        let worker = std::thread::Builder::new()
            .name("cst-stream".into())
            .spawn(move || {
                let mut trees = Trees {
                    handler: Handler::new(config.name.clone(), b.clone(), config.spec_timeout),
                    config,
                    bus: b,
                    envs: HashMap::new(),
                };
                for t in rx {
                    c.received.fetch_add(1, Ordering::Relaxed);
                    match trees.add(t) {
                        Ok(Some(n)) => {
                            c.merged.fetch_add(1, Ordering::Relaxed);
                            c.published.fetch_add(n, Ordering::Relaxed);
                        }
                        Ok(None) => {
                            c.duplicates.fetch_add(1, Ordering::Relaxed);
                        }
                        Err(reason) => {
                            c.refused.fetch_add(1, Ordering::Relaxed);
                            tracing::warn!("cst stream: {reason}");
                        }
                    }
                }
            })
            .map_err(ServiceError::Thread)?;
        let subscriber =
            bus.subscribe::<Trajectory, _>(bus.keys().all_trajectories(), move |update| {
                if let Update::Put { value, .. } = update {
                    let _ = tx.send(value);
                }
            })?;
        Ok(Streamer {
            subscriber: Some(subscriber),
            worker: Some(worker),
            counters,
        })
    }

    pub fn stats(&self) -> StreamStats {
        let c = &self.counters;
        let load = |a: &AtomicU64| a.load(Ordering::Relaxed);
        StreamStats {
            received: load(&c.received),
            merged: load(&c.merged),
            refused: load(&c.refused),
            duplicates: load(&c.duplicates),
            undecodable: self.subscriber.as_ref().map_or(0, Subscriber::bad_messages),
            published: load(&c.published),
        }
    }

    /// Unsubscribes and waits for the worker to finish its queue.
    pub fn shutdown(mut self) {
        self.stop();
    }

    fn stop(&mut self) {
        self.subscriber = None;
        if let Some(w) = self.worker.take() {
            let _ = w.join();
        }
    }
}

impl Drop for Streamer {
    fn drop(&mut self) {
        self.stop();
    }
}

struct Trees {
    handler: Handler,
    config: StreamConfig,
    bus: Bus,
    envs: HashMap<String, SegmentSetup>,
}

impl Trees {
    /// Merges `t` into its env's tree and publishes the tree; returns the skills published, or
    /// `None` for a trajectory (id) the tree already holds.
    fn add(&mut self, t: Trajectory) -> Result<Option<u64>, String> {
        let env = t.env.clone();
        if !self.envs.contains_key(&env) {
            let library = match &self.config.library {
                Some(list) => ModelLibrary::Inline(list.clone()),
                None => ModelLibrary::Env(env.clone()),
            };
            let prefix = format!("{}-{env}", self.config.name);
            let setup = self
                .handler
                .setup(
                    &env,
                    &library,
                    &self.config.params,
                    std::slice::from_ref(&t),
                    &prefix,
                )
                .map_err(|e| format!("trajectory {} (env {env}): {e}", t.id))?;
            self.envs.insert(env.clone(), setup);
        }
        let Some(s) = self.envs.get_mut(&env) else {
            return Err(format!("env {env}: no tree"));
        };
        let id = t.id.clone();
        if s.builder.trajectories().iter().any(|x| x.id == id) {
            return Ok(None);
        }
        s.builder
            .add(t)
            .map_err(|e| format!("trajectory {id} (env {env}): {e}"))?;
        s.skills.created_ms = unix_ms();
        let version = u32::try_from(s.builder.trajectories().len()).unwrap_or(u32::MAX);
        let defs = s
            .builder
            .skill_defs(&s.skills)
            .map_err(|e| format!("skills of env {env} after trajectory {id}: {e}"))?;
        let mut published = 0;
        for mut def in defs {
            def.version = version;
            let key = Name::new("skill", def.id.as_str())
                .map(|n| self.bus.keys().skill(&n))
                .map_err(|e| e.to_string())?;
            self.bus
                .put(&key, &def)
                .map_err(|e: BusError| format!("publishing {}: {e}", def.id))?;
            published += 1;
        }
        tracing::info!(
            "cst stream: trajectory {id} merged into env {env}'s tree ({} skills, version {version})",
            published
        );
        Ok(Some(published))
    }
}
