//! Errors of the library store: database failures, refused writes, schema and lock problems.

use std::path::PathBuf;

use crate::validate::Rejection;

/// Why a store operation failed.
#[derive(Debug, thiserror::Error)]
pub enum LibraryError {
    #[error("skill library database: {0}")]
    Sqlite(#[from] rusqlite::Error),
    #[error("{path}: {error}")]
    Io {
        path: PathBuf,
        error: std::io::Error,
    },
    #[error(
        "{path} is in use by another skill library store (its lock file {lock} is held); give each store its own --db"
    )]
    Locked { path: PathBuf, lock: PathBuf },
    #[error(
        "{path} has schema version {found}, newer than this skillbus understands ({supported}); upgrade skillbus"
    )]
    SchemaTooNew {
        path: PathBuf,
        found: i64,
        supported: i64,
    },
    #[error("{path} is not a skill library database ({reason})")]
    NotALibrary { path: PathBuf, reason: String },
    #[error("rejected ({kind}): {0}", kind = .0.kind())]
    Rejected(Rejection),
    #[error("no skill {id}{}", version.map(|v| format!(" version {v}")).unwrap_or_default())]
    NotFound { id: String, version: Option<u32> },
    #[error("stored {what} of skill {id} version {version} cannot be decoded: {reason}")]
    Corrupt {
        id: String,
        version: u32,
        what: &'static str,
        reason: String,
    },
    #[error("cannot encode a skill for storage: {0}")]
    Encode(String),
    #[error("{0}")]
    Json(#[from] serde_json::Error),
}

impl From<Rejection> for LibraryError {
    fn from(r: Rejection) -> Self {
        LibraryError::Rejected(r)
    }
}
