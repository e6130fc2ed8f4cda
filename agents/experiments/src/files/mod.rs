//! The input and output files of the in-process commands (`cst segment`, `abstraction select`,
//! `abstraction sample`): trajectories as JSON, CBOR or CSV, abstraction libraries and segment
//! parameters as JSON, and a skill tree written out. Every error names its file.

mod json;
mod skills;
mod trajectories;

use std::path::{Path, PathBuf};

pub use json::{read_abstractions, read_json, read_segment_params, write_json};
pub use skills::write_skills;
pub use trajectories::{read_json_trajectories, read_trajectory_file};

use crate::trajectory_csv::CsvError;

/// Why a file could not be read or written.
#[derive(Debug, thiserror::Error)]
pub enum FileError {
    #[error("reading {}", path.display())]
    Read {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("writing {}", path.display())]
    Write {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// Not the JSON expected (`what` says what was).
    #[error("{}: {what}", path.display())]
    Json {
        path: PathBuf,
        what: &'static str,
        #[source]
        source: serde_json::Error,
    },
    #[error("encoding {what}")]
    Encode {
        what: String,
        #[source]
        source: Box<dyn std::error::Error + Send + Sync>,
    },
    #[error("reading {}", path.display())]
    Cbor {
        path: PathBuf,
        #[source]
        source: skillbus_wire::CodecError,
    },
    #[error("reading {}", path.display())]
    Csv {
        path: PathBuf,
        #[source]
        source: CsvError,
    },
    #[error("reading {}: not UTF-8 text (CSV), nor a .cbor file", path.display())]
    NotText { path: PathBuf },
    #[error("the trajectory files hold no trajectory")]
    NoTrajectories,
}

/// The text of `path`.
fn read_text(path: &Path) -> Result<String, FileError> {
    std::fs::read_to_string(path).map_err(|source| FileError::Read {
        path: path.to_owned(),
        source,
    })
}

/// Writes `bytes` to `path`.
fn write(path: &Path, bytes: impl AsRef<[u8]>) -> Result<(), FileError> {
    std::fs::write(path, bytes).map_err(|source| FileError::Write {
        path: path.to_owned(),
        source,
    })
}
