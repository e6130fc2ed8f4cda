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

/// The trajectory and parameter file formats of `skillbus cst segment` (its `--help` shows
/// them).
pub const SEGMENT_FORMATS: &str = "\
Trajectory files:
  *.cbor  one Trajectory, as skillbus_bus::codec writes it.
  other   CSV with a header row:
          episode             rows of one episode are consecutive and form one trajectory
          t                   (optional) the step index, not a state variable
          action              a discrete action index, or
          action_0, action_1  the components of a continuous action
          reward              the reward of the step
          every other column  a state variable, in header order
          One row per state; the last row of an episode is its final state (its action and
          reward are ignored and may be empty). `skillbus demo pinball` writes this format.
  Example:
          episode,x,y,xdot,ydot,action,reward
          0,0.2,0.9,0,0,3,-5
          0,0.2,0.9,0,0.05,3,-5
          0,0.21,0.88,0,0.1,,

Parameters (--params): JSON SegmentParams; a field left out takes its default, e.g.
  {\"noise_variance\": 25.0, \"noise_scale\": 1e-4, \"expected_length\": 50}
  noise_variance, noise_scale  σ_v² and β_v of the noise prior (seed footnote 2)
  noise_prior                  \"mode\" (default: σ_v² is the prior's mode, v = β_v/σ_v²) or
                               \"literal\" (the footnote as printed; improper, over-segments)
  weight_scale                 δ of the weight prior w ~ N(0, σ²δ²I)
  The Fourier bases scale each abstraction's variables over its bounds; the cosine basis is
  flat at both ends, so give bounds a margin (about a quarter of the range) beyond the values
  a variable takes where a value function is still sloped. See docs/decisions/cst-noise-prior.md.";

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
