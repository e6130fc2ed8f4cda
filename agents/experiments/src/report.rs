//! Static reports: find every harness result (summary CSV) in a folder and its direct
//! subfolders, and render its learning curves to PNG and SVG next to it.

use std::path::{Path, PathBuf};

use skillbus_dashboards::figures::{self, CURVES_SIZE, FigureError, LearningCurves};

use crate::{HarnessError, is_summary_csv, read_summary};

/// Why a report could not be made.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    #[error("cannot list the folder {}", path.display())]
    ListDir {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error(transparent)]
    Read(#[from] HarnessError),
    #[error("{}", path.display())]
    Figure {
        path: PathBuf,
        #[source]
        source: FigureError,
    },
}

/// The figures made from one summary CSV, or why they could not be.
#[derive(Debug)]
pub struct ReportItem {
    /// The summary CSV.
    pub source: PathBuf,
    /// The files written (PNG and SVG).
    pub result: Result<Vec<PathBuf>, ReportError>,
}

fn list(dir: &Path) -> Result<Vec<PathBuf>, ReportError> {
    let entries = std::fs::read_dir(dir).map_err(|source| ReportError::ListDir {
        path: dir.to_owned(),
        source,
    })?;
    let mut out: Vec<PathBuf> = entries.filter_map(|e| e.ok().map(|e| e.path())).collect();
    out.sort();
    Ok(out)
}

/// Every summary CSV (recognised by its header, see
/// [`is_summary_csv`]) in `dir` and in its direct
/// subfolders, sorted by path. Hidden entries are skipped.
///
/// # Errors
/// [`ReportError::ListDir`] if `dir` cannot be listed (unreadable subfolders are skipped).
pub fn find_summaries(dir: &Path) -> Result<Vec<PathBuf>, ReportError> {
    let hidden = |p: &Path| {
        p.file_name()
            .is_some_and(|n| n.to_string_lossy().starts_with('.'))
    };
    let mut found = Vec::new();
    for entry in list(dir)? {
        if hidden(&entry) {
            continue;
        }
        if entry.is_dir() {
            let Ok(inner) = list(&entry) else { continue };
            found.extend(
                inner
                    .into_iter()
                    .filter(|p| !hidden(p) && p.is_file() && is_summary_csv(p)),
            );
        } else if is_summary_csv(&entry) {
            found.push(entry);
        }
    }
    found.sort();
    Ok(found)
}

/// Where the learning curves of `summary` go (without extension): `learning-curves` beside a
/// `summary.csv`, `<stem>-learning-curves` beside any other name.
#[must_use]
pub fn curves_stem(summary: &Path) -> PathBuf {
    let stem = summary
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let name = if stem == "summary" {
        "learning-curves".to_owned()
    } else {
        format!("{stem}-learning-curves")
    };
    summary.with_file_name(name)
}

/// Renders the learning curves of one summary CSV (titled by its folder's name) to PNG and SVG.
///
/// # Errors
/// The CSV cannot be read, or a figure cannot be drawn or written.
pub fn render_summary(summary: &Path) -> Result<Vec<PathBuf>, ReportError> {
    let rows = read_summary(summary)?;
    let mut fig = LearningCurves::from_summary(&rows);
    if let Some(name) = summary
        .parent()
        .and_then(Path::file_name)
        .map(|n| n.to_string_lossy().into_owned())
    {
        fig = fig.title(name);
    }
    let stem = curves_stem(summary);
    figures::save_png_and_svg(&fig, &stem, CURVES_SIZE)
        .map_err(|source| ReportError::Figure { path: stem, source })
}

/// Renders every harness result found by [`find_summaries`]; one item per summary CSV, each
/// with its own outcome (one bad file does not stop the others).
///
/// # Errors
/// [`ReportError::ListDir`] if `dir` cannot be listed.
pub fn render_dir(dir: &Path) -> Result<Vec<ReportItem>, ReportError> {
    Ok(find_summaries(dir)?
        .into_iter()
        .map(|source| {
            let result = render_summary(&source);
            ReportItem { source, result }
        })
        .collect())
}
