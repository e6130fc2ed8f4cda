//! `skillbus compare A.csv B.csv`: Welch tests, window by window, that condition A's runs
//! return more than condition B's, from two per-episode CSVs of any experiments (each run's
//! mean return over a window is one sample), and paired t and signed-rank tests when both ran
//! on the same seeds. The experiments' own `tests.csv` are written by the same code.

use std::ops::Range;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use clap::Args;
use skillbus_experiments::CsvText;
use skillbus_experiments::tests_csv::{TESTS_COLUMNS, test_line, test_row};
use skillbus_experiments::{compare_windows, read_condition};

#[derive(Debug, Args)]
pub struct CompareArgs {
    /// Per-episode CSV of the condition expected to do better (e.g. `out/chaining.csv`).
    pub a: PathBuf,
    /// Per-episode CSV of the condition it is tested against (e.g. `baseline/flat.csv`).
    pub b: PathBuf,
    /// Episode windows, 1-based and inclusive: `41-50`, or `1` for one episode; comma-separated
    /// (default: episode 1, episodes 41–50 and the last ten of the shorter file).
    #[arg(long, value_delimiter = ',')]
    pub windows: Vec<String>,
    /// Also write the table as CSV (the columns of an experiment's `tests.csv`).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

pub fn run(a: CompareArgs) -> Result<()> {
    let x = read_condition(&a.a)?;
    let y = read_condition(&a.b)?;
    let episodes = |c: &skillbus_experiments::ConditionResult| {
        c.runs.iter().map(|r| r.episodes.len()).max().unwrap_or(0)
    };
    let last = episodes(&x).min(episodes(&y));
    let windows = if a.windows.is_empty() {
        vec![0..1, 40..50, last.saturating_sub(10)..last]
    } else {
        a.windows
            .iter()
            .map(|w| parse_window(w))
            .collect::<Result<_>>()?
    };
    let tests = compare_windows(&x, &y, &windows);
    if tests.is_empty() {
        bail!(
            "no window holds episodes of both files ({} has {} episodes per run, {} has {})",
            a.a.display(),
            episodes(&x),
            a.b.display(),
            episodes(&y)
        );
    }
    let mut csv = CsvText::new(&TESTS_COLUMNS);
    for t in &tests {
        println!("{}", test_line(&x.name, &y.name, t));
        csv.row(test_row(&x.name, &y.name, t));
    }
    if let Some(path) = &a.out {
        write_file(path, &csv.finish()?)?;
        println!("wrote {}", path.display());
    }
    Ok(())
}

/// `A-B` (1-based, inclusive) or `N` as a 0-based, end-exclusive range.
fn parse_window(w: &str) -> Result<Range<usize>> {
    let num = |s: &str| {
        s.trim()
            .parse::<usize>()
            .ok()
            .filter(|&n| n >= 1)
            .with_context(|| {
                format!("window {w:?}: {s:?} is not an episode number (episodes count from 1)")
            })
    };
    let (lo, hi) = match w.split_once('-') {
        Some((lo, hi)) => (num(lo)?, num(hi)?),
        None => (num(w)?, num(w)?),
    };
    if hi < lo {
        bail!("window {w:?} ends before it starts");
    }
    Ok(lo - 1..hi)
}

pub fn write_file(path: &Path, text: &str) -> Result<()> {
    std::fs::write(path, text).with_context(|| format!("writing {}", path.display()))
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
