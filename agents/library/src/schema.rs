//! The database schema and its versioned migrations, applied in order at open
//! (`PRAGMA user_version` is the number of migrations applied).
//!
//! Layout: `skills` holds one row per skill id with the indexed columns of its latest version;
//! `versions` is the append-only history (policy, initiation classifier, abstraction and
//! termination as CBOR blobs beside the columns); `log` is the store's own commit order of
//! versions and retirements, which replicas read to catch up; `peers` remembers how far this
//! store has read each peer's log; `envs` caches the environment specs skills are validated
//! against. Triggers make `versions` and `log` append-only.

use std::path::Path;

use rusqlite::Connection;

use crate::LibraryError;

/// The migrations, oldest first. Never edit a released one: append a new one.
pub const MIGRATIONS: &[&str] = &[V1, V2];

/// Skills replayed from a fitted spline (the Red Room's manipulation skills) keep it: JSON of
/// the wire `SplinePolicy`, NULL for every other skill.
const V2: &str = "ALTER TABLE versions ADD COLUMN replay TEXT;";

const V1: &str = r#"
CREATE TABLE meta (
    key   TEXT PRIMARY KEY,
    value TEXT NOT NULL
);
INSERT INTO meta (key, value) VALUES ('store_id', lower(hex(randomblob(16))));

CREATE TABLE envs (
    name       TEXT PRIMARY KEY,
    spec       BLOB NOT NULL,          -- CBOR EnvSpec
    updated_ms INTEGER NOT NULL
);

CREATE TABLE log (
    seq     INTEGER PRIMARY KEY AUTOINCREMENT,
    kind    TEXT NOT NULL CHECK (kind IN ('version', 'retire')),
    skill   TEXT NOT NULL,
    version INTEGER NOT NULL,          -- the version stored, or the last one a retirement covers
    at_ms   INTEGER NOT NULL,
    origin  TEXT NOT NULL              -- 'bus', 'put', or 'peer:<store id>'
);

CREATE TABLE skills (
    id           TEXT PRIMARY KEY,
    name         TEXT NOT NULL,
    env          TEXT NOT NULL,
    abstraction  TEXT NOT NULL,
    parent       TEXT,
    agent        TEXT NOT NULL,
    created_ms   INTEGER NOT NULL,
    latest       INTEGER NOT NULL,
    retired_upto INTEGER NOT NULL DEFAULT 0,
    updated_ms   INTEGER NOT NULL
);
CREATE INDEX skills_env ON skills (env, id);
CREATE INDEX skills_abstraction ON skills (abstraction, id);
CREATE INDEX skills_parent ON skills (parent, id);

CREATE TABLE skill_tags (
    tag   TEXT NOT NULL,
    skill TEXT NOT NULL REFERENCES skills (id),
    PRIMARY KEY (tag, skill)
) WITHOUT ROWID;

CREATE TABLE versions (
    skill        TEXT NOT NULL,
    version      INTEGER NOT NULL,
    seq          INTEGER NOT NULL UNIQUE REFERENCES log (seq),
    name         TEXT NOT NULL,
    env          TEXT NOT NULL,
    abstraction  TEXT NOT NULL,
    parent       TEXT,
    tags         TEXT NOT NULL,        -- JSON array
    agent        TEXT NOT NULL,
    trajectories TEXT NOT NULL,        -- JSON array
    note         TEXT NOT NULL,
    created_ms   INTEGER NOT NULL,
    stored_ms    INTEGER NOT NULL,
    abstraction_def BLOB NOT NULL,     -- CBOR Abstraction
    policy       BLOB NOT NULL,        -- CBOR LinearPolicy
    initiation   BLOB NOT NULL,        -- CBOR Classifier
    termination  BLOB NOT NULL,        -- CBOR Termination
    PRIMARY KEY (skill, version)
);

CREATE TRIGGER versions_append_only_update BEFORE UPDATE ON versions
BEGIN SELECT RAISE(ABORT, 'skill versions are append-only'); END;
CREATE TRIGGER versions_append_only_delete BEFORE DELETE ON versions
BEGIN SELECT RAISE(ABORT, 'skill versions are append-only'); END;
CREATE TRIGGER log_append_only_update BEFORE UPDATE ON log
BEGIN SELECT RAISE(ABORT, 'the library log is append-only'); END;
CREATE TRIGGER log_append_only_delete BEFORE DELETE ON log
BEGIN SELECT RAISE(ABORT, 'the library log is append-only'); END;

CREATE TABLE peers (
    store      TEXT PRIMARY KEY,
    last_seq   INTEGER NOT NULL,
    updated_ms INTEGER NOT NULL
);
"#;

/// Applies the migrations `conn` has not had yet, each in its own transaction together with
/// the `user_version` bump. Refuses a database newer than `migrations`.
pub fn migrate(
    conn: &mut Connection,
    path: &Path,
    migrations: &[&str],
) -> Result<(), LibraryError> {
    let supported = migrations.len() as i64;
    let found: i64 = conn.query_row("PRAGMA user_version", [], |r| r.get(0))?;
    if found > supported {
        return Err(LibraryError::SchemaTooNew {
            path: path.to_owned(),
            found,
            supported,
        });
    }
    if found == 0 {
        let tables: i64 = conn.query_row(
            "SELECT count(*) FROM sqlite_schema WHERE type = 'table'",
            [],
            |r| r.get(0),
        )?;
        if tables > 0 {
            return Err(LibraryError::NotALibrary {
                path: path.to_owned(),
                reason: format!("it has {tables} tables but no skill library schema version"),
            });
        }
    }
    for (i, sql) in migrations.iter().enumerate().skip(found as usize) {
        let tx = conn.transaction()?;
        tx.execute_batch(sql)?;
        tx.pragma_update(None, "user_version", (i + 1) as i64)?;
        tx.commit()?;
        tracing::info!(path = %path.display(), "skill library schema migrated to version {}", i + 1);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn migrations_run_once_and_in_order() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("lib.db");
        let mut conn = Connection::open(&path).unwrap();
        // A database made by the first release...
        migrate(&mut conn, &path, &[V1]).unwrap();
        // ...is brought up to date, keeping its store id.
        migrate(&mut conn, &path, MIGRATIONS).unwrap();
        let id: String = conn
            .query_row("SELECT value FROM meta WHERE key = 'store_id'", [], |r| {
                r.get(0)
            })
            .unwrap();
        assert_eq!(id.len(), 32);
        // Again: nothing to do, the store id stays.
        migrate(&mut conn, &path, MIGRATIONS).unwrap();
        let again: String = conn
            .query_row("SELECT value FROM meta WHERE key = 'store_id'", [], |r| {
                r.get(0)
            })
            .unwrap();
        assert_eq!(id, again);
        let replay: i64 = conn
            .query_row(
                "SELECT count(*) FROM pragma_table_info('versions') WHERE name = 'replay'",
                [],
                |r| r.get(0),
            )
            .unwrap();
        assert_eq!(replay, 1, "V2 adds the replay column");
        // A later release adds a migration: only that one runs.
        let later = "ALTER TABLE meta ADD COLUMN note TEXT";
        migrate(&mut conn, &path, &[V1, V2, later]).unwrap();
        let version: i64 = conn
            .query_row("PRAGMA user_version", [], |r| r.get(0))
            .unwrap();
        assert_eq!(version, 3);
        // An older binary refuses the newer database.
        let err = migrate(&mut conn, &path, MIGRATIONS).unwrap_err();
        assert!(
            matches!(
                err,
                LibraryError::SchemaTooNew {
                    found: 3,
                    supported: 2,
                    ..
                }
            ),
            "{err}"
        );
    }

    #[test]
    fn a_foreign_database_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("other.db");
        let mut conn = Connection::open(&path).unwrap();
        conn.execute_batch("CREATE TABLE t (x)").unwrap();
        let err = migrate(&mut conn, &path, MIGRATIONS).unwrap_err();
        assert!(err.to_string().contains("not a skill library"), "{err}");
    }

    #[test]
    fn history_is_append_only() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("lib.db");
        let mut conn = Connection::open(&path).unwrap();
        migrate(&mut conn, &path, MIGRATIONS).unwrap();
        conn.execute(
            "INSERT INTO log (kind, skill, version, at_ms, origin) VALUES ('version', 'a', 1, 0, 'put')",
            [],
        )
        .unwrap();
        let err = conn.execute("DELETE FROM log", []).unwrap_err();
        assert!(err.to_string().contains("append-only"), "{err}");
        let err = conn.execute("UPDATE log SET version = 2", []).unwrap_err();
        assert!(err.to_string().contains("append-only"), "{err}");
    }
}
