//! `LibraryClient`: the library as any process sees it. Reads ask every store and consolidate
//! (latest version per skill); acknowledged writes go to the nearest store, which commits, then
//! passes them on to the replicas.

use std::time::Duration;

use skillbus_bus::msg::{
    ApplicableList, EnvEntry, EnvList, EnvSpec, LibraryStats, LogPage, Message, PutAck, SkillDef,
    SkillPage, SkillRecord,
};
use skillbus_bus::{Bus, BusError, LibraryItem, Name};

use crate::consolidate;
use crate::params::{self, Filter, MAX_LIMIT, Page, selector};

/// Why a library request failed.
#[derive(Debug, thiserror::Error)]
pub enum ClientError {
    #[error(
        "no skill library answers on {key} (is `skillbus library serve` running on this namespace and network?)"
    )]
    NoStore { key: String },
    #[error("{message}")]
    Refused { key: String, message: String },
    #[error(transparent)]
    Bus(#[from] BusError),
    #[error(transparent)]
    Key(#[from] skillbus_bus::KeyError),
}

impl ClientError {
    /// The store's message, when a store answered with an error.
    pub fn refusal(&self) -> Option<&str> {
        match self {
            ClientError::Refused { message, .. } => Some(message),
            _ => None,
        }
    }
}

/// A client of the skill library over the bus.
#[derive(Debug, Clone)]
pub struct LibraryClient {
    bus: Bus,
    timeout: Duration,
}

impl LibraryClient {
    /// `timeout` bounds every request.
    pub fn new(bus: &Bus, timeout: Duration) -> LibraryClient {
        LibraryClient {
            bus: bus.clone(),
            timeout,
        }
    }

    /// Stores `def` and returns once a store has committed it. Version 0 asks the store to
    /// assign the next version. A refused skill is [`ClientError::Refused`] with the reason.
    pub fn put(&self, def: &SkillDef) -> Result<PutAck, ClientError> {
        let key = self.bus.keys().library_put();
        self.bus
            .query::<SkillDef, PutAck>(&key, def, self.timeout)
            .map_err(|e| refused(&key, e))
    }

    /// Retires skill `id` (its history stays) and returns once a store has committed it.
    pub fn retire(&self, id: &str) -> Result<PutAck, ClientError> {
        let key = self.item(LibraryItem::Retire, id)?;
        self.bus
            .get::<PutAck>(&key, self.timeout)
            .map_err(|e| refused(&key, e))
    }

    /// Registers the spec of `env` with every store.
    pub fn register_env(&self, env: &str, spec: &EnvSpec) -> Result<EnvEntry, ClientError> {
        let key = self.item(LibraryItem::Env, env)?;
        let replies = self
            .bus
            .gather::<EnvSpec, EnvEntry>(&key, Some(spec), self.timeout)?;
        first_ok(&key, replies.into_iter().map(|r| r.result).collect())
    }

    /// Skill `id` at `version`, or its latest version on any store.
    pub fn get(&self, id: &str, version: Option<u32>) -> Result<SkillRecord, ClientError> {
        let key = self.item(LibraryItem::Skill, id)?;
        let sel = match version {
            Some(v) => selector(&key, &[("version", v.to_string())]),
            None => key,
        };
        let records = self.all::<SkillRecord>(&sel)?;
        consolidate::latest(records).ok_or(ClientError::NoStore { key: sel })
    }

    /// Every version of `id` any store has, oldest first.
    pub fn versions(&self, id: &str) -> Result<SkillPage, ClientError> {
        let key = self.item(LibraryItem::Versions, id)?;
        let mut page = consolidate::union(self.all::<SkillPage>(&key)?);
        page.skills.sort_by_key(|r| r.skill.version);
        Ok(page)
    }

    /// One page of the skills matching `filter`, latest versions, ordered by id.
    pub fn list(&self, filter: &Filter, page: &Page) -> Result<SkillPage, ClientError> {
        let mut pairs = filter.to_params();
        pairs.extend(page.to_params());
        let sel = selector(&self.bus.keys().library_skills(), &pairs);
        let pages = self.all::<SkillPage>(&sel)?;
        Ok(if filter.versions {
            consolidate::history_pages(pages, page.limit)
        } else {
            consolidate::pages(pages, page.limit)
        })
    }

    /// Every skill matching `filter` (all pages; with `filter.versions`, every version of each).
    pub fn list_all(&self, filter: &Filter) -> Result<Vec<SkillRecord>, ClientError> {
        let mut page = Page {
            limit: MAX_LIMIT,
            ..Page::default()
        };
        let mut out = Vec::new();
        loop {
            let p = self.list(filter, &page)?;
            let last = p.skills.last().map(|r| r.skill.id.clone());
            out.extend(p.skills);
            match (p.next, last) {
                (Some(_), Some(last)) => page.after = Some(last),
                _ => return Ok(out),
            }
        }
    }

    /// The active skills of `env` applicable at `state`, best first.
    pub fn applicable(
        &self,
        env: &str,
        state: &[f64],
        filter: &Filter,
        limit: usize,
    ) -> Result<ApplicableList, ClientError> {
        let key = self.item(LibraryItem::Applicable, env)?;
        let mut pairs = vec![("state", params::format_state(state))];
        pairs.extend(
            filter
                .to_params()
                .into_iter()
                .filter(|(k, _)| matches!(*k, "abstraction" | "tag")),
        );
        pairs.push(("limit", limit.to_string()));
        let sel = selector(&key, &pairs);
        let lists = self.all::<ApplicableList>(&sel)?;
        consolidate::applicable(lists, limit).ok_or(ClientError::NoStore { key: sel })
    }

    /// `root` and its descendants, parents first.
    pub fn tree(&self, root: &str) -> Result<SkillPage, ClientError> {
        let key = self.item(LibraryItem::Tree, root)?;
        Ok(latest_per_id(self.all::<SkillPage>(&key)?))
    }

    /// Every active skill of `env`, parents first.
    pub fn forest(&self, env: &str) -> Result<SkillPage, ClientError> {
        let key = self.item(LibraryItem::Forest, env)?;
        Ok(latest_per_id(self.all::<SkillPage>(&key)?))
    }

    /// Every environment any store knows (the most recently registered spec of each).
    pub fn envs(&self) -> Result<EnvList, ClientError> {
        let key = self.bus.keys().library_envs();
        let mut envs: Vec<EnvEntry> = Vec::new();
        for e in self.all::<EnvList>(&key)?.into_iter().flat_map(|l| l.envs) {
            match envs.iter_mut().find(|x| x.name == e.name) {
                Some(x) if x.updated_ms >= e.updated_ms => {}
                Some(x) => *x = e,
                None => envs.push(e),
            }
        }
        envs.sort_by(|a, b| a.name.cmp(&b.name));
        Ok(EnvList { envs })
    }

    /// The statistics of every store that answers.
    pub fn stats(&self) -> Result<Vec<LibraryStats>, ClientError> {
        let key = self.bus.keys().library_stats();
        let mut s = self.all::<LibraryStats>(&key)?;
        s.sort_by(|a, b| a.store.cmp(&b.store));
        Ok(s)
    }

    /// A page of store `store`'s log after position `after`.
    pub fn log(&self, store: &str, after: u64, limit: usize) -> Result<LogPage, ClientError> {
        let key = self.item(LibraryItem::Log, store)?;
        let sel = selector(
            &key,
            &[("after", after.to_string()), ("limit", limit.to_string())],
        );
        self.bus
            .get::<LogPage>(&sel, self.timeout)
            .map_err(|e| refused(&sel, e))
    }

    fn item(&self, item: LibraryItem, name: &str) -> Result<String, ClientError> {
        let what = match item {
            LibraryItem::Applicable | LibraryItem::Forest | LibraryItem::Env => "env",
            LibraryItem::Log => "store",
            _ => "skill",
        };
        Ok(self.bus.keys().library_item(item, &Name::new(what, name)?))
    }

    /// Every successful reply of every store; the first error when none succeeded.
    fn all<T: Message>(&self, sel: &str) -> Result<Vec<T>, ClientError> {
        let replies = self.bus.gather::<String, T>(sel, None, self.timeout)?;
        let mut oks = Vec::new();
        let mut errs = Vec::new();
        for r in replies {
            match r.result {
                Ok(v) => oks.push(v),
                Err(e) => errs.push(e),
            }
        }
        if oks.is_empty() {
            return Err(match errs.into_iter().find(|e| e != "Timeout") {
                Some(message) => ClientError::Refused {
                    key: sel.to_owned(),
                    message,
                },
                None => ClientError::NoStore {
                    key: sel.to_owned(),
                },
            });
        }
        Ok(oks)
    }
}

/// Merges trees of several stores: one record per id (its latest version), in the order of
/// the store with the most skills.
fn latest_per_id(mut pages: Vec<SkillPage>) -> SkillPage {
    pages.sort_by_key(|p| std::cmp::Reverse(p.skills.len()));
    let mut best: std::collections::HashMap<String, SkillRecord> = std::collections::HashMap::new();
    for r in pages.iter().flat_map(|p| p.skills.iter()) {
        match best.get(&r.skill.id) {
            Some(b) if b.skill.version >= r.skill.version => {}
            _ => {
                best.insert(r.skill.id.clone(), r.clone());
            }
        }
    }
    let mut order = Vec::new();
    for r in pages.iter().flat_map(|p| p.skills.iter()) {
        if let Some(rec) = best.remove(&r.skill.id) {
            order.push(rec);
        }
    }
    SkillPage {
        total: order.len() as u64,
        skills: order,
        next: None,
    }
}

fn first_ok<T>(key: &str, results: Vec<Result<T, String>>) -> Result<T, ClientError> {
    let mut first_err = None;
    for r in results {
        match r {
            Ok(v) => return Ok(v),
            Err(e) if first_err.is_none() => first_err = Some(e),
            Err(_) => {}
        }
    }
    Err(match first_err {
        Some(message) => ClientError::Refused {
            key: key.to_owned(),
            message,
        },
        None => ClientError::NoStore {
            key: key.to_owned(),
        },
    })
}

fn refused(key: &str, e: BusError) -> ClientError {
    match e {
        BusError::Remote { key, message } => ClientError::Refused { key, message },
        BusError::NoResponder { .. } => ClientError::NoStore {
            key: key.to_owned(),
        },
        other => ClientError::Bus(other),
    }
}
