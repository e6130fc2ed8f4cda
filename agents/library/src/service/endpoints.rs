//! The store's bus endpoints: the `skills/**` subscription, the acknowledged writes
//! (`library/put`, `library/retire/{id}`, `library/env/{env}` with a body) handed to the writer,
//! and the read queryables of `library/**`, all declared complete.

use std::sync::Arc;
use std::sync::mpsc::Sender;

use skillbus_bus::endpoints::{Queryable, Request, Responder, Subscriber, Update};
use skillbus_bus::msg::{
    ApplicableList, EnvEntry, EnvList, EnvSpec, LibraryStats, LogPage, PutAck, SkillDef, SkillPage,
    SkillRecord,
};
use skillbus_bus::{Bus, BusError, LibraryItem, Name};

use super::counters::Counters;
use super::writer::Job;
use crate::params::{self, MAX_TREE, Params};
use crate::{Origin, Reader, Rejection};

/// Everything the store declared; dropping it withdraws the store from the bus.
#[derive(Debug)]
pub struct Endpoints {
    _skills: Subscriber<SkillDef>,
    _put: Queryable<SkillDef, PutAck>,
    _retire: Queryable<String, PutAck>,
    _env: Queryable<EnvSpec, EnvEntry>,
    _skill: Queryable<String, SkillRecord>,
    _versions: Queryable<String, SkillPage>,
    _list: Queryable<String, SkillPage>,
    _applicable: Queryable<String, ApplicableList>,
    _tree: Queryable<String, SkillPage>,
    _forest: Queryable<String, SkillPage>,
    _envs: Queryable<String, EnvList>,
    _log: Queryable<String, LogPage>,
    _stats: Queryable<String, LibraryStats>,
}

/// Shared by every handler.
#[derive(Debug, Clone)]
pub struct Shared {
    pub bus: Bus,
    pub reader: Arc<Reader>,
    pub jobs: Sender<Job>,
    pub counters: Arc<Counters>,
    pub started_ms: u64,
}

const SHUTTING_DOWN: &str = "the skill library store is shutting down";

/// Declares every endpoint of the store.
pub fn declare(s: &Shared) -> Result<Endpoints, BusError> {
    let keys = s.bus.keys().clone();

    let (jobs, counters, k) = (s.jobs.clone(), s.counters.clone(), keys.clone());
    let skills = s
        .bus
        .subscribe::<SkillDef, _>(keys.all_skills(), move |u| match u {
            Update::Put { key, value } => {
                let source = key.to_owned();
                if k.parse_skill(key) != Some(value.id.as_str()) {
                    let rej = Rejection::KeyMismatch {
                        key: key.to_owned(),
                        id: value.id.clone(),
                    };
                    counters.reject(&source, &rej);
                    return;
                }
                let _ = jobs.send(Job::Put {
                    def: Box::new(value),
                    origin: Origin::Bus,
                    source,
                    reply: None,
                });
            }
            Update::Delete { key } => match k.parse_skill(key) {
                Some(id) => {
                    let _ = jobs.send(Job::Retire {
                        id: id.to_owned(),
                        origin: Origin::Bus,
                        reply: None,
                    });
                }
                None => tracing::debug!("ignoring a delete on {key}"),
            },
        })?;

    let jobs = s.jobs.clone();
    let put = s.bus.serve_deferred::<SkillDef, PutAck, _>(
        keys.library_put(),
        true,
        move |req, responder| match req.body {
            Some(def) => {
                if let Err(e) = jobs.send(Job::Put {
                    def: Box::new(def),
                    origin: Origin::Put,
                    source: req.key,
                    reply: Some(responder),
                }) && let Job::Put { reply: Some(r), .. } = e.0
                {
                    r.reply_err(SHUTTING_DOWN);
                }
            }
            None => responder.reply_err("library/put takes a SkillDef body"),
        },
    )?;

    let (jobs, k) = (s.jobs.clone(), keys.clone());
    let retire = s.bus.serve_deferred::<String, PutAck, _>(
        keys.library_items(LibraryItem::Retire),
        true,
        move |req, responder| match name_in(&k, LibraryItem::Retire, &req) {
            Ok(id) => {
                if let Err(e) = jobs.send(Job::Retire {
                    id,
                    origin: Origin::Put,
                    reply: Some(responder),
                }) && let Job::Retire { reply: Some(r), .. } = e.0
                {
                    r.reply_err(SHUTTING_DOWN);
                }
            }
            Err(msg) => responder.reply_err(&msg),
        },
    )?;

    let (jobs, k, reader) = (s.jobs.clone(), keys.clone(), s.reader.clone());
    let env = s.bus.serve_deferred::<EnvSpec, EnvEntry, _>(
        keys.library_items(LibraryItem::Env),
        true,
        move |req, responder: Responder<EnvEntry>| {
            let name = match name_in(&k, LibraryItem::Env, &req) {
                Ok(n) => n,
                Err(msg) => return responder.reply_err(&msg),
            };
            match req.body {
                Some(spec) => {
                    if let Err(e) = jobs.send(Job::Env {
                        name,
                        spec: Box::new(spec),
                        reply: responder,
                    }) && let Job::Env { reply, .. } = e.0
                    {
                        reply.reply_err(SHUTTING_DOWN);
                    }
                }
                None => match reader.env(&name) {
                    Ok(Some(entry)) => responder.reply(&entry),
                    Ok(None) => responder.reply_err(&format!("unknown env {name}")),
                    Err(e) => responder.reply_err(&e.to_string()),
                },
            }
        },
    )?;

    let (r, k) = (s.reader.clone(), keys.clone());
    let skill = s.bus.serve_complete(
        keys.library_items(LibraryItem::Skill),
        move |req: Request<String>| {
            let id = name_in(&k, LibraryItem::Skill, &req)?;
            let p = Params::parse(&req.parameters, &["version"])?;
            let version = match p.number("version")? {
                Some(v) => Some(u32::try_from(v).map_err(|_| format!("version {v} is too large"))?),
                None => None,
            };
            r.get(&id, version).map_err(|e| e.to_string())
        },
    )?;

    let (r, k) = (s.reader.clone(), keys.clone());
    let versions = s.bus.serve_complete(
        keys.library_items(LibraryItem::Versions),
        move |req: Request<String>| {
            let id = name_in(&k, LibraryItem::Versions, &req)?;
            Params::parse(&req.parameters, &[])?;
            r.versions(&id).map_err(|e| e.to_string())
        },
    )?;

    let r = s.reader.clone();
    let list = s
        .bus
        .serve_complete(keys.library_skills(), move |req: Request<String>| {
            let (filter, page) = params::list_query(&req.parameters)?;
            r.list(&filter, &page).map_err(|e| e.to_string())
        })?;

    let (r, k) = (s.reader.clone(), keys.clone());
    let applicable = s.bus.serve_complete(
        keys.library_items(LibraryItem::Applicable),
        move |req: Request<String>| {
            let env = name_in(&k, LibraryItem::Applicable, &req)?;
            let q = params::applicable_query(&req.parameters)?;
            r.applicable(&env, &q).map_err(|e| e.to_string())
        },
    )?;

    let (r, k) = (s.reader.clone(), keys.clone());
    let tree = s.bus.serve_complete(
        keys.library_items(LibraryItem::Tree),
        move |req: Request<String>| {
            let root = name_in(&k, LibraryItem::Tree, &req)?;
            let p = Params::parse(&req.parameters, &["retired"])?;
            r.tree(&root, p.flag("retired")?).map_err(|e| e.to_string())
        },
    )?;

    let (r, k) = (s.reader.clone(), keys.clone());
    let forest = s.bus.serve_complete(
        keys.library_items(LibraryItem::Forest),
        move |req: Request<String>| {
            let env = name_in(&k, LibraryItem::Forest, &req)?;
            let p = Params::parse(&req.parameters, &["limit"])?;
            r.forest(&env, p.limit(MAX_TREE, MAX_TREE)?)
                .map_err(|e| e.to_string())
        },
    )?;

    let r = s.reader.clone();
    let envs = s
        .bus
        .serve_complete(keys.library_envs(), move |_req: Request<String>| {
            r.envs().map_err(|e| e.to_string())
        })?;

    let r = s.reader.clone();
    let store = Name::new("store", r.store_id()).map_err(BusError::Key)?;
    let log = s.bus.serve_complete(
        keys.library_item(LibraryItem::Log, &store),
        move |req: Request<String>| {
            let p = Params::parse(&req.parameters, &["after", "limit"])?;
            let after = p.number("after")?.unwrap_or(0);
            r.log_after(after, p.limit(200, params::MAX_LIMIT)?)
                .map_err(|e| e.to_string())
        },
    )?;

    // Undecodable writes are those the session's endpoints refused (counted by the bus).
    let (r, counters, started, bus) = (
        s.reader.clone(),
        s.counters.clone(),
        s.started_ms,
        s.bus.clone(),
    );
    let stats = s
        .bus
        .serve_complete(keys.library_stats(), move |_req: Request<String>| {
            let mut st = r.stats().map_err(|e| e.to_string())?;
            st.rejected = counters.rejected(bus.bad_messages());
            st.duplicates = counters.duplicates();
            st.started_ms = started;
            Ok(st)
        })?;

    let endpoints = Endpoints {
        _skills: skills,
        _put: put,
        _retire: retire,
        _env: env,
        _skill: skill,
        _versions: versions,
        _list: list,
        _applicable: applicable,
        _tree: tree,
        _forest: forest,
        _envs: envs,
        _log: log,
        _stats: stats,
    };
    Ok(endpoints)
}

/// The validated `{name}` of a `library/{item}/{name}` query.
fn name_in<T>(
    keys: &skillbus_bus::Keys,
    item: LibraryItem,
    req: &Request<T>,
) -> Result<String, String> {
    let raw = keys
        .parse_library_item(item, &req.key)
        .ok_or_else(|| format!("{} is not a library/{}/NAME key", req.key, item.as_str()))?;
    Name::new("library query", raw)
        .map(String::from)
        .map_err(|e| e.to_string())
}
