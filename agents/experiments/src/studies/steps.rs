//! Steps per episode for experiments measured that way (seed Fig. 4.8, 4.9): the per-episode
//! summary of steps across runs (`steps-summary.csv`), its learning curves (`steps.png`/`.svg`)
//! and Welch tests of "fewer steps" between conditions over episode windows (`step-tests.csv`; the returns' tests are `tests.csv`).

use std::ops::Range;
use std::path::{Path, PathBuf};

use super::Result;
use crate::format::STEP_TESTS_COLUMNS;
use crate::{
    ConditionResult, Context, CsvText, ExperimentResult, SummaryRow, summarize, welch,
    write_summary,
};
use skillbus_dashboards::figures::{CURVES_SIZE, LearningCurves, save_png_and_svg};

/// Each run's mean steps over `window` (runs with no episode there left out).
fn window_steps(c: &ConditionResult, window: &Range<usize>) -> Vec<f64> {
    c.runs
        .iter()
        .filter_map(|r| {
            let eps = r
                .episodes
                .get(window.start..window.end.min(r.episodes.len()))?;
            (!eps.is_empty())
                .then(|| eps.iter().map(|e| e.steps as f64).sum::<f64>() / eps.len() as f64)
        })
        .collect()
}

/// Writes `steps-summary.csv` and the steps learning curves into `dir`.
pub fn write_steps(result: &ExperimentResult, dir: &Path, title: &str) -> Result<Vec<PathBuf>> {
    let mut rows = Vec::new();
    for c in &result.conditions {
        let episodes = c.runs.iter().map(|r| r.episodes.len()).max().unwrap_or(0);
        for e in 0..episodes {
            let values = window_steps(c, &(e..e + 1));
            rows.push(SummaryRow::new(&c.name, e as u64, summarize(&values)));
        }
    }
    let path = dir.join("steps-summary.csv");
    write_summary(&path, &rows).with_context(|| format!("writing {}", path.display()))?;
    let mut fig = LearningCurves::from_summary(&rows).title(title);
    fig.y_label = "steps per episode".to_owned();
    let mut files = vec![path];
    files.extend(save_png_and_svg(&fig, dir.join("steps"), CURVES_SIZE)?);
    Ok(files)
}

/// Welch tests that condition `a` takes fewer steps than `b` over each window, written to
/// `step-tests.csv` (pairs with a missing condition, windows past the end are skipped); returns
/// the file and one printable line per test.
pub fn write_step_tests(
    result: &ExperimentResult,
    pairs: &[(&str, &str)],
    windows: &[Range<usize>],
    dir: &Path,
) -> Result<(PathBuf, Vec<String>)> {
    let mut lines = Vec::new();
    let mut out = CsvText::new(&STEP_TESTS_COLUMNS);
    for &(a, b) in pairs {
        let (Some(ca), Some(cb)) = (result.condition(a), result.condition(b)) else {
            continue;
        };
        for w in windows {
            if w.start >= w.end || w.end > result.episodes {
                continue;
            }
            let (x, y) = (window_steps(ca, w), window_steps(cb, w));
            let (sx, sy) = (summarize(&x), summarize(&y));
            // P(b has more steps than a).
            let t = welch(&y, &x);
            lines.push(format!(
                "episodes {}-{}: {a} {:.0} (sd {:.0}) vs {b} {:.0} (sd {:.0}) steps: Welch t = {:.2}, df = {:.1}, one-sided p({a} fewer) = {:.2e}",
                w.start + 1,
                w.end,
                sx.mean,
                sx.sd,
                sy.mean,
                sy.sd,
                t.t,
                t.df,
                t.p_greater
            ));
            out.row([
                format!("{}-{}", w.start + 1, w.end),
                a.to_owned(),
                b.to_owned(),
                sx.n.to_string(),
                sy.n.to_string(),
                sx.mean.to_string(),
                sy.mean.to_string(),
                sx.sd.to_string(),
                sy.sd.to_string(),
                t.t.to_string(),
                t.df.to_string(),
                t.p_greater.to_string(),
            ]);
        }
    }
    let path = dir.join("step-tests.csv");
    super::write_text(&path, &out.finish()?)?;
    Ok((path, lines))
}
