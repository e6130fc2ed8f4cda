//! Writing the harness CSVs (formats in [`format`](mod@super::format)).

use std::path::Path;

use crate::error::HarnessError;
use crate::format::{EPISODE_COLUMNS, EpisodeRow, SUMMARY_COLUMNS, encode_options};
use skillbus_stats::SummaryRow;

fn csv_err(path: &Path) -> impl FnOnce(csv::Error) -> HarnessError + '_ {
    move |source| HarnessError::Csv {
        path: path.to_owned(),
        source,
    }
}

/// Writes a per-episode CSV (replacing `path`).
///
/// # Errors
/// [`HarnessError::Csv`] naming the file.
pub fn write_episodes(path: &Path, rows: &[EpisodeRow]) -> Result<(), HarnessError> {
    let mut w = csv::Writer::from_path(path).map_err(csv_err(path))?;
    w.write_record(EPISODE_COLUMNS).map_err(csv_err(path))?;
    for r in rows {
        w.write_record([
            r.condition.clone(),
            r.run.to_string(),
            r.seed.to_string(),
            r.episode.to_string(),
            r.ret.to_string(),
            r.steps.to_string(),
            encode_options(&r.options_used),
        ])
        .map_err(csv_err(path))?;
    }
    w.flush().map_err(|source| HarnessError::Io {
        path: path.to_owned(),
        source,
    })
}

/// Writes a summary CSV (replacing `path`).
///
/// # Errors
/// [`HarnessError::Csv`] naming the file.
pub fn write_summary(path: &Path, rows: &[SummaryRow]) -> Result<(), HarnessError> {
    let mut w = csv::Writer::from_path(path).map_err(csv_err(path))?;
    w.write_record(SUMMARY_COLUMNS).map_err(csv_err(path))?;
    for r in rows {
        w.write_record([
            r.condition.clone(),
            r.episode.to_string(),
            r.n.to_string(),
            r.mean.to_string(),
            r.sd.to_string(),
            r.ci95.to_string(),
        ])
        .map_err(csv_err(path))?;
    }
    w.flush().map_err(|source| HarnessError::Io {
        path: path.to_owned(),
        source,
    })
}
