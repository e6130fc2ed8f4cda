//! JSON files: any serde value, abstraction libraries and CST segment parameters.

use std::path::Path;

use serde::Serialize;
use serde::de::DeserializeOwned;
use skillbus_wire::msg::{Abstraction, SegmentParams};

use super::{FileError, read_text, write};

/// The JSON value in `path`; `what` says what it should have been, in the error.
pub fn read_json<T: DeserializeOwned>(path: &Path, what: &'static str) -> Result<T, FileError> {
    let text = read_text(path)?;
    serde_json::from_str(&text).map_err(|source| FileError::Json {
        path: path.to_owned(),
        what,
        source,
    })
}

/// Writes `value` to `path` as compact JSON.
pub fn write_json<T: Serialize + ?Sized>(path: &Path, value: &T) -> Result<(), FileError> {
    let text = serde_json::to_string(value).map_err(|e| FileError::Encode {
        what: path.display().to_string(),
        source: Box::new(e),
    })?;
    write(path, text)
}

/// A JSON list of abstractions.
pub fn read_abstractions(path: &Path) -> Result<Vec<Abstraction>, FileError> {
    read_json(path, "not a JSON list of abstractions")
}

/// JSON `SegmentParams` (a field left out takes its default), or the defaults without a file.
pub fn read_segment_params(path: Option<&Path>) -> Result<SegmentParams, FileError> {
    match path {
        None => Ok(SegmentParams::default()),
        Some(path) => read_json(path, "not JSON SegmentParams"),
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn bad_parameters_name_the_file_and_the_line() {
        let dir = tempfile::tempdir().unwrap();
        let bad = dir.path().join("bad.json");
        let text = "{\n  \"noise_variance\": 25.0,\n  \"noise_prior\": \"flat\"\n}\n";
        std::fs::write(&bad, text).unwrap();
        let e = read_segment_params(Some(&bad)).unwrap_err();
        assert_eq!(
            e.to_string(),
            format!("{}: not JSON SegmentParams", bad.display())
        );
        let cause = std::error::Error::source(&e).unwrap().to_string();
        assert!(
            cause.contains("flat") && cause.contains("line 3"),
            "{cause}"
        );
        assert_eq!(read_segment_params(None).unwrap(), SegmentParams::default());
        let missing = dir.path().join("none.json");
        let e = read_abstractions(&missing).unwrap_err();
        assert_eq!(e.to_string(), format!("reading {}", missing.display()));
    }
}
