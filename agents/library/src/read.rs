//! The store's read side: a skill by id and version, its history, filtered and paged
//! listings, applicability at a state, trees, environments, the replication log, statistics
//! and the integrity check. Reads use connections of their own (WAL: they never wait for
//! writes), a few of them, so that queries answered on different threads run side by side.

use std::collections::{HashSet, VecDeque};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, MutexGuard, TryLockError};

use rusqlite::types::Value;
use rusqlite::{Connection, OptionalExtension, params, params_from_iter};
use skillbus_bus::codec;
use skillbus_bus::msg::{
    ApplicableList, ApplicableSkill, Classifier, EnvEntry, EnvList, EnvSpec, LibraryStats,
    LogEntry, LogPage, SkillPage, SkillRecord,
};

use crate::LibraryError;
use crate::db;
use crate::index::{Index, IndexChange, IndexEntry};
use crate::params::{ApplicableQuery, Filter, MAX_TREE, Page, encode_cursor};
use crate::rows::{VERSION_COLUMNS, from_i64, record_from_row, to_i64};

/// `SELECT` of a record: the latest-or-given version joined with its skill's retired flag.
fn record_sql(tail: &str) -> String {
    format!(
        "SELECT {VERSION_COLUMNS}, (s.retired_upto >= s.latest) FROM versions v \
         JOIN skills s ON s.id = v.skill {tail}"
    )
}

/// Read connections of a running store's [`Reader`]: the store answers each kind of query on
/// a thread of its own, and these let up to this many of them read at once.
pub const READ_CONNECTIONS: usize = 4;

/// A read-only view of a library database.
#[derive(Debug)]
pub struct Reader {
    conns: Vec<Mutex<Connection>>,
    /// Where the next [`Reader::conn`] starts looking for a free connection.
    next: AtomicUsize,
    index: Arc<Index>,
    path: PathBuf,
    store_id: String,
}

impl Reader {
    /// Opens an existing database read-only, with its own index (for tools and tests; a
    /// running store hands out readers with [`crate::Store::reader`]).
    pub fn open(path: &Path) -> Result<Reader, LibraryError> {
        let conn = db::open_reader(path)?;
        let index = Arc::new(Index::default());
        index.apply(load_index(&conn)?);
        Reader::over(path, index, vec![conn])
    }

    /// A reader with [`READ_CONNECTIONS`] connections sharing `index`.
    pub(crate) fn with_index(path: &Path, index: Arc<Index>) -> Result<Reader, LibraryError> {
        let conns = (0..READ_CONNECTIONS)
            .map(|_| db::open_reader(path))
            .collect::<Result<Vec<_>, _>>()?;
        Reader::over(path, index, conns)
    }

    fn over(
        path: &Path,
        index: Arc<Index>,
        conns: Vec<Connection>,
    ) -> Result<Reader, LibraryError> {
        let store_id = db::store_id(&conns[0])?;
        Ok(Reader {
            conns: conns.into_iter().map(Mutex::new).collect(),
            next: AtomicUsize::new(0),
            index,
            path: path.to_owned(),
            store_id,
        })
    }

    /// Read connections (1 for a tool's reader, [`READ_CONNECTIONS`] for a store's).
    pub fn connections(&self) -> usize {
        self.conns.len()
    }

    pub fn store_id(&self) -> &str {
        &self.store_id
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// A free connection, or (all busy) the next one's turn.
    fn conn(&self) -> MutexGuard<'_, Connection> {
        let n = self.conns.len();
        let start = self.next.fetch_add(1, Ordering::Relaxed) % n;
        for k in 0..n {
            match self.conns[(start + k) % n].try_lock() {
                Ok(g) => return g,
                Err(TryLockError::Poisoned(p)) => return p.into_inner(),
                Err(TryLockError::WouldBlock) => {}
            }
        }
        match self.conns[start].lock() {
            Ok(g) => g,
            Err(poisoned) => poisoned.into_inner(),
        }
    }

    /// Skill `id` at `version`, or its latest version.
    pub fn get(&self, id: &str, version: Option<u32>) -> Result<SkillRecord, LibraryError> {
        let conn = self.conn();
        let found = match version {
            Some(v) => conn
                .prepare_cached(&record_sql("WHERE v.skill = ?1 AND v.version = ?2"))?
                .query_row(params![id, v], |r| Ok(record_from_row(r)))
                .optional()?,
            None => conn
                .prepare_cached(&record_sql("WHERE v.skill = ?1 AND v.version = s.latest"))?
                .query_row([id], |r| Ok(record_from_row(r)))
                .optional()?,
        };
        found.transpose()?.ok_or(LibraryError::NotFound {
            id: id.to_owned(),
            version,
        })
    }

    /// Every version of `id`, oldest first.
    pub fn versions(&self, id: &str) -> Result<SkillPage, LibraryError> {
        let conn = self.conn();
        let mut stmt = conn.prepare_cached(&record_sql("WHERE v.skill = ?1 ORDER BY v.version"))?;
        let skills = collect(stmt.query([id])?)?;
        if skills.is_empty() {
            return Err(LibraryError::NotFound {
                id: id.to_owned(),
                version: None,
            });
        }
        Ok(SkillPage {
            total: skills.len() as u64,
            skills,
            next: None,
        })
    }

    /// Latest versions of the skills matching `filter`, ordered by id, one page.
    pub fn list(&self, filter: &Filter, page: &Page) -> Result<SkillPage, LibraryError> {
        let mut conds: Vec<&str> = Vec::new();
        let mut args: Vec<Value> = Vec::new();
        for (cond, v) in [
            ("s.env = ?", &filter.env),
            ("s.abstraction = ?", &filter.abstraction),
            ("s.parent = ?", &filter.parent),
            (
                "EXISTS (SELECT 1 FROM skill_tags t WHERE t.skill = s.id AND t.tag = ?)",
                &filter.tag,
            ),
        ] {
            if let Some(v) = v {
                conds.push(cond);
                args.push(Value::Text(v.clone()));
            }
        }
        if !filter.retired {
            conds.push("s.retired_upto < s.latest");
        }
        let where_all = if conds.is_empty() {
            String::new()
        } else {
            format!("WHERE {}", conds.join(" AND "))
        };
        let conn = self.conn();
        let total: i64 = conn
            .prepare_cached(&format!("SELECT count(*) FROM skills s {where_all}"))?
            .query_row(params_from_iter(args.iter()), |r| r.get(0))?;
        let mut page_args = args.clone();
        if let Some(after) = &page.after {
            conds.push("s.id > ?");
            page_args.push(Value::Text(after.clone()));
        }
        let where_page = if conds.is_empty() {
            String::new()
        } else {
            format!("AND {}", conds.join(" AND "))
        };
        page_args.push(Value::Integer(page.limit as i64 + 1));
        page_args.push(Value::Integer(page.offset as i64));
        let sql = record_sql(&format!(
            "WHERE v.version = s.latest {where_page} ORDER BY s.id LIMIT ? OFFSET ?"
        ));
        let mut stmt = conn.prepare_cached(&sql)?;
        let mut skills = collect(stmt.query(params_from_iter(page_args.iter()))?)?;
        let next = if skills.len() > page.limit {
            skills.truncate(page.limit);
            skills.last().map(|r| encode_cursor(&r.skill.id))
        } else {
            None
        };
        if filter.versions {
            let mut history = conn.prepare_cached(&record_sql(
                "WHERE v.skill = ?1 AND v.version <= ?2 ORDER BY v.version",
            ))?;
            let mut all = Vec::with_capacity(skills.len());
            for latest in skills {
                let versions = collect(
                    history.query(rusqlite::params![latest.skill.id, latest.skill.version])?,
                )?;
                // A version history shares its skill's retirement, as the latest says it.
                all.extend(versions.into_iter().map(|mut v| {
                    v.retired = latest.retired;
                    v
                }));
            }
            skills = all;
        }
        Ok(SkillPage {
            skills,
            total: from_i64(total),
            next,
        })
    }

    /// The active skills of `env` whose initiation set contains the query's state, best first.
    pub fn applicable(
        &self,
        env: &str,
        q: &ApplicableQuery,
    ) -> Result<ApplicableList, LibraryError> {
        // An env the store has never seen has no skills: nothing applies.
        let vars = self.env(env)?.map(|e| e.spec.variables.len());
        if let Some(vars) = vars
            && q.state.len() != vars
        {
            return Err(LibraryError::Rejected(crate::Rejection::ClassifierInputs {
                what: "the queried state",
                got: q.state.len(),
                expected: vars,
                env: env.to_owned(),
            }));
        }
        let hits = self.index.applicable(
            env,
            &q.state,
            q.abstraction.as_deref(),
            q.tag.as_deref(),
            q.limit,
        );
        let mut skills = Vec::with_capacity(hits.hits.len());
        for h in hits.hits {
            // The index may run a commit ahead of this connection's snapshot: skip a miss.
            match self.get(&h.id, Some(h.version)) {
                Ok(record) => skills.push(ApplicableSkill {
                    record,
                    score: h.score,
                }),
                Err(LibraryError::NotFound { .. }) => {}
                Err(e) => return Err(e),
            }
        }
        Ok(ApplicableList {
            env: env.to_owned(),
            state: q.state.clone(),
            skills,
            candidates: hits.candidates,
            accepted: hits.accepted,
        })
    }

    /// `root` and every skill below it (by parent links), breadth first, latest versions.
    pub fn tree(&self, root: &str, retired: bool) -> Result<SkillPage, LibraryError> {
        let root_rec = self.get(root, None)?;
        let mut order = vec![root_rec];
        let mut seen: HashSet<String> = HashSet::from([root.to_owned()]);
        let mut queue = VecDeque::from([root.to_owned()]);
        let conn = self.conn();
        let mut stmt = conn.prepare_cached(&record_sql(
            "WHERE v.version = s.latest AND s.parent = ?1 AND (?2 OR s.retired_upto < s.latest) ORDER BY s.id",
        ))?;
        while let Some(id) = queue.pop_front() {
            for rec in collect(stmt.query(params![id, retired])?)? {
                if order.len() >= MAX_TREE {
                    break;
                }
                if seen.insert(rec.skill.id.clone()) {
                    queue.push_back(rec.skill.id.clone());
                    order.push(rec);
                }
            }
        }
        Ok(SkillPage {
            total: order.len() as u64,
            skills: order,
            next: None,
        })
    }

    /// Every active skill of `env`, parents before children (roots: no parent, or a parent
    /// that is not an active skill of `env`), at most `limit`.
    pub fn forest(&self, env: &str, limit: usize) -> Result<SkillPage, LibraryError> {
        let conn = self.conn();
        let mut stmt = conn.prepare_cached(&record_sql(
            "WHERE v.version = s.latest AND s.env = ?1 AND s.retired_upto < s.latest ORDER BY s.id",
        ))?;
        let all = collect(stmt.query([env])?)?;
        let total = all.len() as u64;
        let ids: HashSet<&str> = all.iter().map(|r| r.skill.id.as_str()).collect();
        let is_root = |r: &SkillRecord| r.skill.parent.as_deref().is_none_or(|p| !ids.contains(p));
        let mut order: Vec<usize> = Vec::with_capacity(all.len());
        let mut queue: VecDeque<usize> = (0..all.len()).filter(|&i| is_root(&all[i])).collect();
        let mut placed = vec![false; all.len()];
        while let Some(i) = queue.pop_front() {
            if placed[i] {
                continue;
            }
            placed[i] = true;
            order.push(i);
            let id = all[i].skill.id.as_str();
            queue.extend(
                (0..all.len())
                    .filter(|&j| !placed[j] && all[j].skill.parent.as_deref() == Some(id)),
            );
        }
        // Skills in a parent cycle have no root: append them in id order.
        order.extend((0..all.len()).filter(|&i| !placed[i]));
        order.truncate(limit);
        let mut slots: Vec<Option<SkillRecord>> = all.into_iter().map(Some).collect();
        let skills = order.into_iter().filter_map(|i| slots[i].take()).collect();
        Ok(SkillPage {
            skills,
            total,
            next: None,
        })
    }

    /// The spec of `env`, if registered.
    pub fn env(&self, env: &str) -> Result<Option<EnvEntry>, LibraryError> {
        let conn = self.conn();
        let row: Option<(Vec<u8>, i64)> = conn
            .prepare_cached("SELECT spec, updated_ms FROM envs WHERE name = ?1")?
            .query_row([env], |r| Ok((r.get(0)?, r.get(1)?)))
            .optional()?;
        row.map(|(bytes, updated)| decode_env(env, &bytes, updated))
            .transpose()
    }

    /// Every registered environment.
    pub fn envs(&self) -> Result<EnvList, LibraryError> {
        let conn = self.conn();
        let mut stmt =
            conn.prepare_cached("SELECT name, spec, updated_ms FROM envs ORDER BY name")?;
        let mut rows = stmt.query([])?;
        let mut envs = Vec::new();
        while let Some(row) = rows.next()? {
            let name: String = row.get(0)?;
            let bytes: Vec<u8> = row.get(1)?;
            envs.push(decode_env(&name, &bytes, row.get(2)?)?);
        }
        Ok(EnvList { envs })
    }

    /// Up to `limit` log entries after position `after`.
    pub fn log_after(&self, after: u64, limit: usize) -> Result<LogPage, LibraryError> {
        let conn = self.conn();
        let head: i64 =
            conn.query_row("SELECT coalesce(max(seq), 0) FROM log", [], |r| r.get(0))?;
        let mut stmt = conn.prepare_cached(
            "SELECT seq, kind, skill, version, at_ms FROM log WHERE seq > ?1 ORDER BY seq LIMIT ?2",
        )?;
        let raw: Vec<(i64, String, String, u32, i64)> = stmt
            .query_map(params![to_i64(after), limit as i64 + 1], |r| {
                Ok((r.get(0)?, r.get(1)?, r.get(2)?, r.get(3)?, r.get(4)?))
            })?
            .collect::<Result<_, _>>()?;
        let more = raw.len() > limit;
        let mut record = conn.prepare_cached(&record_sql("WHERE v.seq = ?1"))?;
        let mut entries = Vec::with_capacity(raw.len().min(limit));
        for (seq, kind, skill, version, at_ms) in raw.into_iter().take(limit) {
            let seq_u = from_i64(seq);
            if kind == "version" {
                let mut rows = record.query([seq])?;
                if let Some(row) = rows.next()? {
                    let mut record = record_from_row(row)?;
                    // The log carries versions, not the skill's current state.
                    record.retired = false;
                    entries.push(LogEntry::Version {
                        seq: seq_u,
                        record: Box::new(record),
                    });
                }
            } else {
                entries.push(LogEntry::Retire {
                    seq: seq_u,
                    id: skill,
                    up_to: version,
                    at_ms: from_i64(at_ms),
                });
            }
        }
        Ok(LogPage {
            store: self.store_id.clone(),
            entries,
            head: from_i64(head),
            more,
        })
    }

    /// How far this store has read `peer`'s log.
    pub fn peer_cursor(&self, peer: &str) -> Result<u64, LibraryError> {
        let conn = self.conn();
        let seq: Option<i64> = conn
            .prepare_cached("SELECT last_seq FROM peers WHERE store = ?1")?
            .query_row([peer], |r| r.get(0))
            .optional()?;
        Ok(seq.map_or(0, from_i64))
    }

    /// Counts of what this store holds (the service adds its rejection counters).
    pub fn stats(&self) -> Result<LibraryStats, LibraryError> {
        let conn = self.conn();
        let one = |sql: &str| -> Result<u64, LibraryError> {
            Ok(from_i64(conn.query_row(sql, [], |r| r.get::<_, i64>(0))?))
        };
        Ok(LibraryStats {
            store: self.store_id.clone(),
            skills: one("SELECT count(*) FROM skills")?,
            retired: one("SELECT count(*) FROM skills WHERE retired_upto >= latest")?,
            versions: one("SELECT count(*) FROM versions")?,
            envs: one("SELECT count(*) FROM envs")?,
            log_head: one("SELECT coalesce(max(seq), 0) FROM log")?,
            ..LibraryStats::default()
        })
    }

    /// `PRAGMA integrity_check` plus the store's own invariants; `["ok"]` when all hold.
    pub fn integrity_check(&self) -> Result<Vec<String>, LibraryError> {
        let conn = self.conn();
        let mut problems: Vec<String> = conn
            .prepare("PRAGMA integrity_check")?
            .query_map([], |r| r.get::<_, String>(0))?
            .collect::<Result<_, _>>()?;
        if problems == ["ok"] {
            problems.clear();
        }
        let checks = [
            (
                "SELECT count(*) FROM skills s WHERE s.latest != (SELECT max(version) FROM versions v WHERE v.skill = s.id)",
                "skills whose latest is not their highest stored version",
            ),
            (
                "SELECT count(*) FROM versions v LEFT JOIN log l ON l.seq = v.seq WHERE l.seq IS NULL OR l.kind != 'version' OR l.skill != v.skill OR l.version != v.version",
                "versions without their log entry",
            ),
            (
                "SELECT count(*) FROM log l WHERE l.kind = 'version' AND NOT EXISTS (SELECT 1 FROM versions v WHERE v.seq = l.seq)",
                "log entries without their version",
            ),
        ];
        for (sql, what) in checks {
            let n: i64 = conn.query_row(sql, [], |r| r.get(0))?;
            if n > 0 {
                problems.push(format!("{n} {what}"));
            }
        }
        if problems.is_empty() {
            problems.push("ok".to_owned());
        }
        Ok(problems)
    }
}

fn collect(mut rows: rusqlite::Rows<'_>) -> Result<Vec<SkillRecord>, LibraryError> {
    let mut out = Vec::new();
    while let Some(row) = rows.next()? {
        out.push(record_from_row(row)?);
    }
    Ok(out)
}

fn decode_env(name: &str, bytes: &[u8], updated: i64) -> Result<EnvEntry, LibraryError> {
    let spec: EnvSpec = codec::decode_unchecked(bytes).map_err(|e| LibraryError::Corrupt {
        id: format!("env {name}"),
        version: 0,
        what: "spec",
        reason: e.to_string(),
    })?;
    Ok(EnvEntry {
        name: name.to_owned(),
        spec,
        updated_ms: from_i64(updated),
    })
}

/// The index entries of every active skill's latest version.
pub(crate) fn load_index(conn: &Connection) -> Result<Vec<IndexChange>, LibraryError> {
    let mut stmt = conn.prepare(
        "SELECT s.id, s.env, s.latest, v.abstraction, v.tags, v.initiation FROM skills s \
         JOIN versions v ON v.skill = s.id AND v.version = s.latest WHERE s.retired_upto < s.latest",
    )?;
    let mut rows = stmt.query([])?;
    let mut out = Vec::new();
    while let Some(row) = rows.next()? {
        let id: String = row.get(0)?;
        let version: u32 = row.get(2)?;
        let tags: String = row.get(4)?;
        let bytes: Vec<u8> = row.get(5)?;
        let corrupt = |what, reason: String| LibraryError::Corrupt {
            id: id.clone(),
            version,
            what,
            reason,
        };
        let initiation: Classifier = codec::decode_unchecked(&bytes)
            .map_err(|e| corrupt("initiation classifier", e.to_string()))?;
        let tags: Vec<String> =
            serde_json::from_str(&tags).map_err(|e| corrupt("tags", e.to_string()))?;
        out.push(IndexChange::Upsert {
            env: row.get(1)?,
            id: id.clone(),
            entry: IndexEntry {
                version,
                abstraction: row.get(3)?,
                tags,
                initiation,
            },
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use crate::synth::{pinball_spec, skill};
    use crate::{Origin, Store};
    use std::time::Duration;

    /// Whether `reader` answers a get within a second while one of its connections is held.
    fn answers_while_one_is_held(reader: &Reader) -> bool {
        let held = reader.conn();
        let (tx, rx) = std::sync::mpsc::channel();
        std::thread::scope(|s| {
            s.spawn(|| {
                let _ = tx.send(reader.get("a", None).is_ok());
            });
            let answered = rx.recv_timeout(Duration::from_secs(1)).unwrap_or(false);
            drop(held);
            answered
        })
    }

    #[test]
    fn cached_reads_are_not_compiled_again_for_each_value() {
        let dir = tempfile::tempdir().unwrap();
        let mut store = Store::open(&dir.path().join("lib.db")).unwrap();
        store.register_env("pinball", pinball_spec()).unwrap();
        for i in 0..5 {
            store.put(skill(&format!("s{i}"), 1), Origin::Put).unwrap();
        }
        let reader = store.reader().unwrap();
        let conn = reader.conn();
        let sql = record_sql("WHERE v.skill = ?1 AND v.version = ?2");
        for i in 0..5 {
            conn.prepare_cached(&sql)
                .unwrap()
                .query_row(params![format!("s{i}"), 1], |_| Ok(()))
                .unwrap();
        }
        let st = conn.prepare_cached(&sql).unwrap();
        assert_eq!(st.get_status(rusqlite::StatementStatus::RePrepare), 0);
    }

    #[test]
    fn a_stores_reader_reads_on_several_connections_at_once() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("lib.db");
        let mut store = Store::open(&path).unwrap();
        store.register_env("pinball", pinball_spec()).unwrap();
        store.put(skill("a", 1), Origin::Put).unwrap();
        let reader = store.reader().unwrap();
        assert_eq!(reader.connections(), READ_CONNECTIONS);
        assert!(answers_while_one_is_held(&reader));
        // The negative control: a reader with one connection waits for it.
        let single = Reader::open(&path).unwrap();
        assert_eq!(single.connections(), 1);
        assert!(!answers_while_one_is_held(&single));
    }
}
