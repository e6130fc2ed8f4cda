//! Trajectory files: JSON (one `Trajectory` or an array, for `abstraction select`), and the
//! CBOR-or-CSV files of `cst segment`.

use std::path::{Path, PathBuf};

use skillbus_wire::msg::Trajectory;

use super::{FileError, read_json};
use crate::trajectory_csv;

/// The trajectories of JSON files holding one `Trajectory` or an array of them, in order.
///
/// # Errors
/// A file cannot be read or parsed, or they hold no trajectory at all.
pub fn read_json_trajectories(paths: &[PathBuf]) -> Result<Vec<Trajectory>, FileError> {
    #[derive(serde::Deserialize)]
    #[serde(untagged)]
    enum OneOrMany {
        Many(Vec<Trajectory>),
        One(Box<Trajectory>),
    }
    let mut out = Vec::new();
    for p in paths {
        match read_json::<OneOrMany>(p, "not a JSON trajectory nor an array of them")? {
            OneOrMany::Many(ts) => out.extend(ts),
            OneOrMany::One(t) => out.push(*t),
        }
    }
    if out.is_empty() {
        return Err(FileError::NoTrajectories);
    }
    Ok(out)
}

/// The trajectories of one file: `*.cbor` holds one `Trajectory` as the wire codec writes it;
/// anything else is CSV in the format of [`trajectory_csv`], its trajectories named after the
/// file's stem.
pub fn read_trajectory_file(path: &Path) -> Result<Vec<Trajectory>, FileError> {
    let bytes = std::fs::read(path).map_err(|source| FileError::Read {
        path: path.to_owned(),
        source,
    })?;
    if path.extension().is_some_and(|e| e == "cbor") {
        let t = skillbus_wire::codec::decode_unchecked::<Trajectory>(&bytes).map_err(|source| {
            FileError::Cbor {
                path: path.to_owned(),
                source,
            }
        })?;
        return Ok(vec![t]);
    }
    let text = String::from_utf8(bytes).map_err(|_| FileError::NotText {
        path: path.to_owned(),
    })?;
    let stem = path
        .file_stem()
        .map_or_else(|| "csv".to_owned(), |s| s.to_string_lossy().into_owned());
    trajectory_csv::parse(&text, &stem).map_err(|source| FileError::Csv {
        path: path.to_owned(),
        source,
    })
}
