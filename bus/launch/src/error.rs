//! The errors of the launch crate: a manifest error names the file, line and column (the style
//! of the Pinball configuration errors); a supervisor error names the process.

use std::fmt;

/// Where a manifest error is: file name, and 1-based line and column when it is at a place in
/// the text.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub struct ManifestError {
    /// The file name, or what the caller passed to [`crate::Manifest::parse`] as its origin.
    pub file: String,
    /// 1-based line and column of the offending value; `None` for whole-file problems.
    pub at: Option<(usize, usize)>,
    /// What was wrong.
    pub kind: ManifestErrorKind,
}

impl fmt::Display for ManifestError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.at {
            Some((line, column)) => write!(f, "{}:{line}:{column}: {}", self.file, self.kind),
            None => write!(f, "{}: {}", self.file, self.kind),
        }
    }
}

/// What was wrong with a manifest.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ManifestErrorKind {
    /// TOML syntax, an unknown key or a value of the wrong type.
    #[error("{0}")]
    Toml(String),
    /// Two processes with one name.
    #[error("process name {0:?} is used twice")]
    DuplicateName(String),
    /// A process name or the namespace is not a valid key chunk.
    #[error("{0}")]
    BadName(String),
    /// An `after` naming no job of the same host, or a cycle.
    #[error("{0}")]
    After(String),
    /// A process with nothing to run.
    #[error("process {0:?} has an empty `run`")]
    EmptyRun(String),
    /// The file could not be read.
    #[error("cannot read the file: {0}")]
    Io(String),
}

/// Why the supervisor stopped before its processes did.
#[derive(Debug, thiserror::Error)]
pub enum SupervisorError {
    #[error("starting {name}")]
    Spawn {
        name: String,
        #[source]
        source: std::io::Error,
    },
}
