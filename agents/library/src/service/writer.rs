//! The writer thread: owns the [`Store`], takes writes from the subscription, the
//! acknowledged-write queryables and catch-up in arrival order, commits consecutive puts in one
//! transaction (one disk sync), then acknowledges them. Learns unknown environments by asking
//! their simulators (`sim/{env}/spec`) before validating.

use std::collections::HashMap;
use std::sync::Arc;
use std::sync::mpsc::{Receiver, Sender};
use std::time::{Duration, Instant};

use skillbus_bus::endpoints::Responder;
use skillbus_bus::msg::{EnvEntry, EnvSpec, LogPage, PutAck, SkillDef};
use skillbus_bus::{Bus, LibraryItem, Name};

use super::counters::Counters;
use crate::{Applied, LibraryError, Origin, Store};

/// Most puts committed together.
const MAX_BATCH: usize = 256;
/// How long an environment whose simulator did not answer is not asked again.
const NEGATIVE_CACHE: Duration = Duration::from_secs(10);

/// A unit of work for the writer.
#[derive(Debug)]
pub enum Job {
    Put {
        def: Box<SkillDef>,
        origin: Origin,
        /// Where it came from, for logs (`skills/x from …`, `library/put`).
        source: String,
        reply: Option<Responder<PutAck>>,
    },
    Retire {
        id: String,
        origin: Origin,
        reply: Option<Responder<PutAck>>,
    },
    Env {
        name: String,
        spec: Box<EnvSpec>,
        reply: Responder<EnvEntry>,
    },
    /// Environments a peer knows; registered here only where this store has none.
    LearnEnvs {
        envs: Vec<EnvEntry>,
        done: Sender<()>,
    },
    Apply {
        page: LogPage,
        done: Sender<Result<Applied, String>>,
    },
    /// Finish: everything queued before this was handled.
    Stop,
}

/// Settings of the writer.
#[derive(Debug, Clone)]
pub struct WriterConfig {
    /// Ask `sim/{env}/spec` for environments the store does not know.
    pub fetch_specs: bool,
    pub spec_timeout: Duration,
}

/// Runs the writer until every sender is dropped.
pub fn run(
    mut store: Store,
    bus: Bus,
    jobs: Receiver<Job>,
    counters: Arc<Counters>,
    config: WriterConfig,
) {
    let mut w = Writer {
        bus,
        counters,
        config,
        unreachable: HashMap::new(),
    };
    let mut pending: Option<Job> = None;
    loop {
        let job = match pending.take() {
            Some(j) => j,
            None => match jobs.recv() {
                Ok(j) => j,
                Err(_) => break,
            },
        };
        match job {
            Job::Put {
                def,
                origin,
                source,
                reply,
            } => {
                let mut batch = vec![(*def, origin, source, reply)];
                while batch.len() < MAX_BATCH {
                    match jobs.try_recv() {
                        Ok(Job::Put {
                            def,
                            origin,
                            source,
                            reply,
                        }) => batch.push((*def, origin, source, reply)),
                        Ok(other) => {
                            pending = Some(other);
                            break;
                        }
                        Err(_) => break,
                    }
                }
                w.puts(&mut store, batch);
            }
            Job::Stop => break,
            Job::Retire { id, origin, reply } => w.retire(&mut store, &id, origin, reply),
            Job::Env { name, spec, reply } => match store.register_env(&name, *spec) {
                Ok(entry) => {
                    tracing::info!("registered env {name}");
                    w.unreachable.remove(&name);
                    reply.reply(&entry);
                }
                Err(e) => reply.reply_err(&e.to_string()),
            },
            Job::LearnEnvs { envs, done } => {
                for e in envs {
                    if store.env(&e.name).is_none() {
                        match store.register_env(&e.name, e.spec) {
                            Ok(_) => tracing::info!("learned env {} from a peer store", e.name),
                            Err(err) => tracing::warn!("cannot register env {}: {err}", e.name),
                        }
                    }
                }
                let _ = done.send(());
            }
            Job::Apply { page, done } => {
                for env in unknown_envs(
                    &store,
                    page.entries.iter().filter_map(|e| match e {
                        skillbus_bus::msg::LogEntry::Version { record, .. } => Some(&record.skill),
                        _ => None,
                    }),
                ) {
                    w.learn_env(&mut store, &env);
                }
                let r = store.apply_log(&page).map_err(|e| e.to_string());
                if let Ok(applied) = &r {
                    for (id, rej) in &applied.rejected {
                        w.counters
                            .reject(&format!("peer {} ({id})", page.store), rej);
                    }
                }
                let _ = done.send(r);
            }
        }
    }
    tracing::debug!("library writer stopped");
}

fn unknown_envs<'a>(store: &Store, defs: impl Iterator<Item = &'a SkillDef>) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for d in defs {
        if store.env(&d.env).is_none() && !out.contains(&d.env) {
            out.push(d.env.clone());
        }
    }
    out
}

struct Writer {
    bus: Bus,
    counters: Arc<Counters>,
    config: WriterConfig,
    /// Environments whose simulator did not answer, and when it was last asked.
    unreachable: HashMap<String, Instant>,
}

type PutItem = (SkillDef, Origin, String, Option<Responder<PutAck>>);

impl Writer {
    fn puts(&mut self, store: &mut Store, batch: Vec<PutItem>) {
        for env in unknown_envs(store, batch.iter().map(|(d, ..)| d)) {
            self.learn_env(store, &env);
        }
        let mut items = Vec::with_capacity(batch.len());
        let mut meta = Vec::with_capacity(batch.len());
        for (def, origin, source, reply) in batch {
            // Acknowledged writes are passed on to the replicas once stored.
            let echo = (origin == Origin::Put).then(|| def.clone());
            items.push((def, origin));
            meta.push((source, reply, echo));
        }
        let results = match store.put_batch(items) {
            Ok(r) => r,
            Err(e) => {
                tracing::error!("cannot commit {} skill versions: {e}", meta.len());
                for (_, reply, _) in meta {
                    if let Some(r) = reply {
                        r.reply_err(&format!("store could not commit: {e}"));
                    }
                }
                return;
            }
        };
        for (result, (source, reply, echo)) in results.into_iter().zip(meta) {
            match result {
                Ok(stored) => {
                    if stored.duplicate {
                        self.counters.duplicate();
                    } else if let Some(mut def) = echo {
                        def.version = stored.version;
                        self.publish(&def);
                    }
                    if let Some(r) = reply {
                        r.reply(&PutAck {
                            id: stored.id,
                            version: stored.version,
                            duplicate: stored.duplicate,
                            store: store.store_id().to_owned(),
                        });
                    }
                }
                Err(LibraryError::Rejected(rej)) => {
                    self.counters.reject(&source, &rej);
                    if let Some(r) = reply {
                        r.reply_err(&LibraryError::Rejected(rej).to_string());
                    }
                }
                Err(e) => {
                    tracing::error!(%source, "cannot store a skill: {e}");
                    if let Some(r) = reply {
                        r.reply_err(&e.to_string());
                    }
                }
            }
        }
    }

    fn retire(
        &mut self,
        store: &mut Store,
        id: &str,
        origin: Origin,
        reply: Option<Responder<PutAck>>,
    ) {
        let acknowledged = origin == Origin::Put;
        match store.retire(id, None, origin) {
            Ok(r) => {
                if !r.duplicate {
                    tracing::info!("retired skill {id} (up to version {})", r.up_to);
                    if acknowledged && let Ok(name) = Name::new("skill", id) {
                        // Replicas retire it too.
                        let key = self.bus.keys().skill(&name);
                        if let Err(e) = self.bus.delete(&key) {
                            tracing::warn!("cannot pass the retirement of {id} on: {e}");
                        }
                    }
                }
                if let Some(reply) = reply {
                    reply.reply(&PutAck {
                        id: r.id,
                        version: r.up_to,
                        duplicate: r.duplicate,
                        store: store.store_id().to_owned(),
                    });
                }
            }
            Err(e) => {
                if reply.is_none() {
                    tracing::warn!("cannot retire skill {id}: {e}");
                }
                if let Some(reply) = reply {
                    reply.reply_err(&e.to_string());
                }
            }
        }
    }

    fn publish(&self, def: &SkillDef) {
        let Ok(name) = Name::new("skill", def.id.as_str()) else {
            return;
        };
        let key = self.bus.keys().skill(&name);
        if let Err(e) = self.bus.put_remote(&key, def) {
            tracing::warn!("cannot pass skill {} on to the replicas: {e}", def.id);
        }
    }

    /// Learns the spec of `env` from its simulator (`sim/{env}/spec`, unless turned off) or
    /// from another store (`library/env/{env}`), and registers it; remembers a failure for a
    /// while so a stream of skills for an absent env does not stall the writer.
    fn learn_env(&mut self, store: &mut Store, env: &str) {
        if self
            .unreachable
            .get(env)
            .is_some_and(|t| t.elapsed() < NEGATIVE_CACHE)
        {
            return;
        }
        let Ok(name) = Name::new("env", env) else {
            return;
        };
        let timeout = self.config.spec_timeout;
        let sim_key = self.bus.keys().sim_spec(&name);
        let from_sim = self
            .config
            .fetch_specs
            .then(|| self.bus.get::<EnvSpec>(&sim_key, timeout).ok())
            .flatten()
            .map(|spec| (spec, sim_key.clone()));
        let found = from_sim.or_else(|| {
            let key = self.bus.keys().library_item(LibraryItem::Env, &name);
            let replies = self
                .bus
                .gather::<String, EnvEntry>(&key, None, timeout)
                .ok()?;
            replies
                .into_iter()
                .find_map(|r| r.result.ok())
                .map(|e| (e.spec, format!("{key} (a peer store)")))
        });
        match found {
            Some((spec, from)) => match store.register_env(env, spec) {
                Ok(_) => {
                    tracing::info!("learned env {env} from {from}");
                    self.unreachable.remove(env);
                }
                Err(e) => tracing::warn!("cannot register env {env}: {e}"),
            },
            None => {
                tracing::info!(
                    "env {env} is unknown here, to its simulator and to the other stores"
                );
                self.unreachable.insert(env.to_owned(), Instant::now());
            }
        }
    }
}
