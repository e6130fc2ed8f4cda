//! The store's write side: append a validated version, retire a skill, register an
//! environment, apply a peer's log page. Every write commits before it returns, and the
//! applicability index is updated only after the commit.

use std::collections::HashMap;
use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use rusqlite::{Connection, OptionalExtension, Transaction, params};
use skillbus_bus::codec;
use skillbus_bus::msg::{EnvEntry, EnvSpec, LogEntry, LogPage, SkillDef};

use crate::LibraryError;
use crate::db::{self, now_ms};
use crate::index::{Index, IndexChange, IndexEntry};
use crate::read::Reader;
use crate::rows::{self, VERSION_COLUMNS, from_i64, to_i64};
use crate::validate::{Rejection, check_names, validate};

/// Where a write came from (kept in the log).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Origin {
    /// An announcement on `skills/{id}`.
    Bus,
    /// An acknowledged write on `library/put` (or an import).
    Put,
    /// Another store's log, during catch-up.
    Peer(String),
}

impl Origin {
    fn as_log(&self) -> String {
        match self {
            Origin::Bus => "bus".to_owned(),
            Origin::Put => "put".to_owned(),
            Origin::Peer(p) => format!("peer:{p}"),
        }
    }

    /// Only acknowledged writes may leave the version to the store (version 0).
    fn may_assign_version(&self) -> bool {
        matches!(self, Origin::Put)
    }
}

/// A stored (or already present) version.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Stored {
    pub id: String,
    pub version: u32,
    /// Exactly this version was already stored; nothing changed.
    pub duplicate: bool,
}

/// A recorded (or already covered) retirement.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Retired {
    pub id: String,
    pub up_to: u32,
    pub duplicate: bool,
}

/// What applying a peer's log page did.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Applied {
    pub versions: u64,
    pub retirements: u64,
    pub duplicates: u64,
    /// Entries refused by this store's validation (with their reason).
    pub rejected: Vec<(String, Rejection)>,
}

/// The writing side of a library database. One per database file (a lock file enforces it).
#[derive(Debug)]
pub struct Store {
    conn: Connection,
    path: PathBuf,
    store_id: String,
    index: Arc<Index>,
    envs: HashMap<String, EnvSpec>,
    _lock: File,
}

impl Store {
    /// Opens or creates the library at `path`, migrating its schema, and loads the index.
    pub fn open(path: &Path) -> Result<Store, LibraryError> {
        let lock = db::lock(path)?;
        let conn = db::open_writer(path)?;
        let store_id = db::store_id(&conn)?;
        let mut envs = HashMap::new();
        {
            let mut stmt = conn.prepare("SELECT name, spec FROM envs")?;
            let mut rows = stmt.query([])?;
            while let Some(row) = rows.next()? {
                let name: String = row.get(0)?;
                let bytes: Vec<u8> = row.get(1)?;
                match codec::decode_unchecked::<EnvSpec>(&bytes) {
                    Ok(spec) => {
                        envs.insert(name, spec);
                    }
                    Err(e) => tracing::warn!("stored spec of env {name} is unreadable: {e}"),
                }
            }
        }
        let index = Arc::new(Index::default());
        index.apply(crate::read::load_index(&conn)?);
        Ok(Store {
            conn,
            path: path.to_owned(),
            store_id,
            index,
            envs,
            _lock: lock,
        })
    }

    /// This database's store id (random, fixed at creation).
    pub fn store_id(&self) -> &str {
        &self.store_id
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// A read-only view sharing this store's index.
    pub fn reader(&self) -> Result<Reader, LibraryError> {
        Reader::with_index(&self.path, self.index.clone())
    }

    /// The spec of `env`, if known.
    pub fn env(&self, env: &str) -> Option<&EnvSpec> {
        self.envs.get(env)
    }

    /// Registers (or replaces) the spec of `env`. Existing skills are not re-validated.
    pub fn register_env(&mut self, name: &str, spec: EnvSpec) -> Result<EnvEntry, LibraryError> {
        skillbus_bus::Name::new("env", name).map_err(|e| Rejection::BadName(e.to_string()))?;
        let bytes = codec::encode(&spec).map_err(|e| Rejection::Undecodable(e.to_string()))?;
        let updated_ms = now_ms();
        self.conn.execute(
            "INSERT INTO envs (name, spec, updated_ms) VALUES (?1, ?2, ?3) \
             ON CONFLICT (name) DO UPDATE SET spec = excluded.spec, updated_ms = excluded.updated_ms",
            params![name, bytes, to_i64(updated_ms)],
        )?;
        self.envs.insert(name.to_owned(), spec.clone());
        Ok(EnvEntry {
            name: name.to_owned(),
            spec,
            updated_ms,
        })
    }

    /// Validates and appends one version, committing before it returns.
    pub fn put(&mut self, def: SkillDef, origin: Origin) -> Result<Stored, LibraryError> {
        let mut results = self.put_batch(vec![(def, origin)])?;
        results.pop().unwrap_or(Err(LibraryError::NotFound {
            id: String::new(),
            version: None,
        }))
    }

    /// Validates and appends several versions in one transaction (one disk sync for all):
    /// each gets its own result; a refused one does not affect the others. Returns `Err` only
    /// when the transaction itself could not commit (then nothing was stored).
    pub fn put_batch(
        &mut self,
        items: Vec<(SkillDef, Origin)>,
    ) -> Result<Vec<Result<Stored, LibraryError>>, LibraryError> {
        let mut changes = Vec::new();
        let mut results = Vec::with_capacity(items.len());
        let tx = self.conn.transaction()?;
        let stored_ms = now_ms();
        for (def, origin) in items {
            results.push(put_one(
                &tx,
                &self.envs,
                def,
                &origin,
                stored_ms,
                &mut changes,
            ));
        }
        tx.commit()?;
        self.index.apply(changes);
        Ok(results)
    }

    /// Retires `id` up to `up_to` (default: its latest version), committing before it returns.
    /// A later version makes the skill active again.
    pub fn retire(
        &mut self,
        id: &str,
        up_to: Option<u32>,
        origin: Origin,
    ) -> Result<Retired, LibraryError> {
        let mut changes = Vec::new();
        let tx = self.conn.transaction()?;
        let r = retire_one(&tx, id, up_to, &origin, now_ms(), &mut changes)?;
        tx.commit()?;
        self.index.apply(changes);
        Ok(r)
    }

    /// How far this store has read `peer`'s log.
    pub fn peer_cursor(&self, peer: &str) -> Result<u64, LibraryError> {
        let seq: Option<i64> = self
            .conn
            .query_row("SELECT last_seq FROM peers WHERE store = ?1", [peer], |r| {
                r.get(0)
            })
            .optional()?;
        Ok(seq.map_or(0, from_i64))
    }

    /// Applies a page of `peer`'s log and advances the cursor, in one transaction.
    pub fn apply_log(&mut self, page: &LogPage) -> Result<Applied, LibraryError> {
        let origin = Origin::Peer(page.store.clone());
        let mut changes = Vec::new();
        let mut applied = Applied::default();
        let tx = self.conn.transaction()?;
        let now = now_ms();
        let mut last = self_cursor(&tx, &page.store)?;
        for entry in &page.entries {
            last = last.max(entry.seq());
            match entry {
                LogEntry::Version { record, .. } => {
                    let def = record.skill.clone();
                    let id = def.id.clone();
                    match put_one(
                        &tx,
                        &self.envs,
                        def,
                        &origin,
                        record.stored_ms,
                        &mut changes,
                    ) {
                        Ok(s) if s.duplicate => applied.duplicates += 1,
                        Ok(_) => applied.versions += 1,
                        Err(LibraryError::Rejected(r)) => applied.rejected.push((id, r)),
                        Err(e) => return Err(e),
                    }
                }
                LogEntry::Retire { id, up_to, .. } => {
                    match retire_one(&tx, id, Some(*up_to), &origin, now, &mut changes) {
                        Ok(r) if r.duplicate => applied.duplicates += 1,
                        Ok(_) => applied.retirements += 1,
                        // A retirement of a skill this store refused: nothing to retire.
                        Err(LibraryError::NotFound { .. }) => {}
                        Err(e) => return Err(e),
                    }
                }
            }
        }
        tx.execute(
            "INSERT INTO peers (store, last_seq, updated_ms) VALUES (?1, ?2, ?3) \
             ON CONFLICT (store) DO UPDATE SET last_seq = excluded.last_seq, updated_ms = excluded.updated_ms",
            params![page.store, to_i64(last), to_i64(now)],
        )?;
        tx.commit()?;
        self.index.apply(changes);
        Ok(applied)
    }
}

fn self_cursor(tx: &Transaction<'_>, peer: &str) -> Result<u64, LibraryError> {
    let seq: Option<i64> = tx
        .query_row("SELECT last_seq FROM peers WHERE store = ?1", [peer], |r| {
            r.get(0)
        })
        .optional()?;
    Ok(seq.map_or(0, from_i64))
}

/// The skills row of `id`: (latest version, retired up to).
fn skill_row(tx: &Transaction<'_>, id: &str) -> Result<Option<(u32, u32)>, LibraryError> {
    Ok(tx
        .prepare_cached("SELECT latest, retired_upto FROM skills WHERE id = ?1")?
        .query_row([id], |r| Ok((r.get(0)?, r.get(1)?)))
        .optional()?)
}

fn stored_def(
    tx: &Transaction<'_>,
    id: &str,
    version: u32,
) -> Result<Option<SkillDef>, LibraryError> {
    let sql =
        format!("SELECT {VERSION_COLUMNS} FROM versions v WHERE v.skill = ?1 AND v.version = ?2");
    let mut stmt = tx.prepare_cached(&sql)?;
    let mut rows = stmt.query(params![id, version])?;
    match rows.next()? {
        Some(row) => Ok(Some(rows::def_from_row(row, 0)?.0)),
        None => Ok(None),
    }
}

fn append_log(
    tx: &Transaction<'_>,
    kind: &str,
    id: &str,
    version: u32,
    at_ms: u64,
    origin: &Origin,
) -> Result<i64, LibraryError> {
    tx.prepare_cached(
        "INSERT INTO log (kind, skill, version, at_ms, origin) VALUES (?1, ?2, ?3, ?4, ?5)",
    )?
    .execute(params![kind, id, version, to_i64(at_ms), origin.as_log()])?;
    Ok(tx.last_insert_rowid())
}

fn put_one(
    tx: &Transaction<'_>,
    envs: &HashMap<String, EnvSpec>,
    mut def: SkillDef,
    origin: &Origin,
    stored_ms: u64,
    changes: &mut Vec<IndexChange>,
) -> Result<Stored, LibraryError> {
    check_names(&def)?;
    if def.version == 0 && !origin.may_assign_version() {
        return Err(Rejection::Version(format!(
            "skill {} has version 0; announcements must carry their version (1, 2, …); only library/put assigns the next one",
            def.id
        ))
        .into());
    }
    let spec = envs
        .get(&def.env)
        .ok_or_else(|| Rejection::UnknownEnv(def.env.clone()))?;
    validate(&def, spec)?;
    let row = skill_row(tx, &def.id)?;
    let latest = row.map_or(0, |(l, _)| l);
    if def.version == 0 {
        def.version = latest + 1;
    }
    if let Some(existing) = stored_def(tx, &def.id, def.version)? {
        if existing == def {
            return Ok(Stored {
                id: def.id,
                version: def.version,
                duplicate: true,
            });
        }
        return Err(Rejection::VersionConflict {
            id: def.id,
            version: def.version,
            next: latest + 1,
        }
        .into());
    }
    let retired_upto = row.map_or(0, |(_, r)| r);
    let change = in_savepoint(tx, || {
        write_version(tx, &def, latest, retired_upto, origin, stored_ms)
    })?;
    changes.extend(change);
    Ok(Stored {
        id: def.id,
        version: def.version,
        duplicate: false,
    })
}

/// Runs `f` inside a savepoint: on error its writes are undone, the transaction goes on.
fn in_savepoint<T>(
    tx: &Transaction<'_>,
    f: impl FnOnce() -> Result<T, LibraryError>,
) -> Result<T, LibraryError> {
    tx.execute_batch("SAVEPOINT item")?;
    match f() {
        Ok(v) => {
            tx.execute_batch("RELEASE item")?;
            Ok(v)
        }
        Err(e) => {
            let _ = tx.execute_batch("ROLLBACK TO item; RELEASE item");
            Err(e)
        }
    }
}

/// Appends the log entry and the version row; makes it the skill's latest when it is newer.
fn write_version(
    tx: &Transaction<'_>,
    def: &SkillDef,
    latest: u32,
    retired_upto: u32,
    origin: &Origin,
    stored_ms: u64,
) -> Result<Option<IndexChange>, LibraryError> {
    let seq = append_log(tx, "version", &def.id, def.version, stored_ms, origin)?;
    rows::insert_version(tx, def, seq, stored_ms)?;
    if def.version <= latest {
        // An older version filled in (catch-up): history only.
        return Ok(None);
    }
    tx.prepare_cached(
        "INSERT INTO skills (id, name, env, abstraction, parent, agent, created_ms, latest, updated_ms) \
         VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9) \
         ON CONFLICT (id) DO UPDATE SET name = excluded.name, env = excluded.env, \
         abstraction = excluded.abstraction, parent = excluded.parent, agent = excluded.agent, \
         created_ms = excluded.created_ms, latest = excluded.latest, updated_ms = excluded.updated_ms",
    )?
    .execute(params![
        def.id,
        def.name,
        def.env,
        def.abstraction.name,
        def.parent,
        def.provenance.agent,
        to_i64(def.created_ms),
        def.version,
        to_i64(stored_ms),
    ])?;
    tx.prepare_cached("DELETE FROM skill_tags WHERE skill = ?1")?
        .execute([&def.id])?;
    for tag in &def.tags {
        tx.prepare_cached("INSERT OR IGNORE INTO skill_tags (tag, skill) VALUES (?1, ?2)")?
            .execute(params![tag, def.id])?;
    }
    Ok((def.version > retired_upto).then(|| IndexChange::Upsert {
        env: def.env.clone(),
        id: def.id.clone(),
        entry: IndexEntry {
            version: def.version,
            abstraction: def.abstraction.name.clone(),
            tags: def.tags.clone(),
            initiation: def.initiation.clone(),
        },
    }))
}

fn retire_one(
    tx: &Transaction<'_>,
    id: &str,
    up_to: Option<u32>,
    origin: &Origin,
    at_ms: u64,
    changes: &mut Vec<IndexChange>,
) -> Result<Retired, LibraryError> {
    let Some((latest, retired_upto)) = skill_row(tx, id)? else {
        return Err(LibraryError::NotFound {
            id: id.to_owned(),
            version: None,
        });
    };
    let up_to = up_to.unwrap_or(latest);
    if up_to <= retired_upto {
        return Ok(Retired {
            id: id.to_owned(),
            up_to: retired_upto,
            duplicate: true,
        });
    }
    append_log(tx, "retire", id, up_to, at_ms, origin)?;
    tx.prepare_cached("UPDATE skills SET retired_upto = ?2, updated_ms = ?3 WHERE id = ?1")?
        .execute(params![id, up_to, to_i64(at_ms)])?;
    if up_to >= latest {
        changes.push(IndexChange::Remove { id: id.to_owned() });
    }
    Ok(Retired {
        id: id.to_owned(),
        up_to,
        duplicate: false,
    })
}
