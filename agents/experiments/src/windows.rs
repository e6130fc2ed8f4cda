//! `skillbus compare`'s side of the window tests: episode windows as people write them (`41-50`,
//! `1`: 1-based, inclusive), the default windows, and two per-episode CSVs compared.

use std::ops::Range;
use std::path::Path;

use crate::{ConditionResult, ExperimentError, WindowTest, compare_windows, read_condition};

/// Why a window cannot be read: the window as written, and what is wrong with it.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("window {window:?}: {problem}")]
pub struct WindowError {
    pub window: String,
    pub problem: String,
}

/// `A-B` (1-based, inclusive) or `N` as a 0-based, end-exclusive range.
///
/// # Errors
/// A bound that is not an episode number (from 1), or an end before the start.
pub fn parse_window(w: &str) -> Result<Range<usize>, WindowError> {
    let error = |problem: String| WindowError {
        window: w.to_owned(),
        problem,
    };
    let num = |s: &str| {
        s.trim()
            .parse::<usize>()
            .ok()
            .filter(|&n| n >= 1)
            .ok_or_else(|| {
                error(format!(
                    "{s:?} is not an episode number (episodes count from 1)"
                ))
            })
    };
    let (lo, hi) = match w.split_once('-') {
        Some((lo, hi)) => (num(lo)?, num(hi)?),
        None => (num(w)?, num(w)?),
    };
    if hi < lo {
        return Err(error("ends before it starts".into()));
    }
    Ok(lo - 1..hi)
}

/// The most episodes any run of `c` has.
pub fn episodes(c: &ConditionResult) -> usize {
    c.runs.iter().map(|r| r.episodes.len()).max().unwrap_or(0)
}

/// Two conditions read back from their per-episode CSVs and their tests.
#[derive(Debug, Clone)]
pub struct FileComparison {
    pub a: ConditionResult,
    pub b: ConditionResult,
    pub tests: Vec<WindowTest>,
}

/// Tests that the condition in CSV `a` returns more than the one in `b` over `windows` (none:
/// episode 1, episodes 41–50 and the last ten of the shorter file).
///
/// # Errors
/// A file cannot be read, or no window holds episodes of both.
pub fn compare_files(
    a: &Path,
    b: &Path,
    windows: &[Range<usize>],
) -> Result<FileComparison, ExperimentError> {
    let x = read_condition(a)?;
    let y = read_condition(b)?;
    let last = episodes(&x).min(episodes(&y));
    let windows = if windows.is_empty() {
        vec![0..1, 40..50, last.saturating_sub(10)..last]
    } else {
        windows.to_vec()
    };
    let tests = compare_windows(&x, &y, &windows);
    if tests.is_empty() {
        return Err(ExperimentError::Invalid(format!(
            "no window holds episodes of both files ({} has {} episodes per run, {} has {})",
            a.display(),
            episodes(&x),
            b.display(),
            episodes(&y)
        )));
    }
    Ok(FileComparison { a: x, b: y, tests })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn windows_parse_one_based_and_inclusive() {
        assert_eq!(parse_window("41-50").unwrap(), 40..50);
        assert_eq!(parse_window("1").unwrap(), 0..1);
        assert_eq!(parse_window(" 3 - 4 ").unwrap(), 2..4);
        for bad in ["0-10", "5-4", "x", "1-", ""] {
            let e = parse_window(bad).unwrap_err().to_string();
            assert!(e.contains(&format!("{bad:?}")), "{bad}: {e}");
        }
    }
}
