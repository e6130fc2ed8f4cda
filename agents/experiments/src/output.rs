//! What every experiment writes and reports of its conditions: the per-episode and summary
//! CSVs with their learning curves, the first/last-ten summary line, the step count.

use std::path::{Path, PathBuf};

use crate::{ConditionResult, ExperimentError, ExperimentResult, report};

/// Writes the CSVs of `result` into `dir` and draws its learning curves next to them; returns
/// the files written (per-episode CSVs, `summary.csv`, the figures).
///
/// # Errors
/// A file that cannot be written or drawn.
pub fn write_results(
    result: &ExperimentResult,
    dir: &Path,
) -> Result<Vec<PathBuf>, ExperimentError> {
    let written = result.write_csv(dir)?;
    let figures = report::render_summary(&written.summary)?;
    let mut files = written.episodes;
    files.push(written.summary);
    files.extend(figures);
    Ok(files)
}

/// Mean return of the first and the last ten episodes of `c`, with 95 % confidence intervals.
pub fn window_summary(c: &ConditionResult, episodes: usize) -> String {
    let w = 10.min(episodes);
    let first = c.window_stats(0..w);
    let last = c.window_stats(episodes - w..episodes);
    format!(
        "{}: mean return, episodes 1-{w}: {:.1} ± {:.1}; episodes {}-{episodes}: {:.1} ± {:.1} (95 % CI over {} runs)",
        c.name,
        first.mean,
        first.ci95,
        episodes - w + 1,
        last.mean,
        last.ci95,
        first.n
    )
}

/// Primitive steps taken over every run and episode of `result`.
pub fn total_steps(result: &ExperimentResult) -> u64 {
    result
        .conditions
        .iter()
        .flat_map(|c| &c.runs)
        .flat_map(|r| &r.episodes)
        .map(|e| e.steps)
        .sum()
}

/// What an experiment prints after its runs: [`window_summary`] of every condition and the step
/// rate over `elapsed` seconds.
pub fn summary_lines(result: &ExperimentResult, episodes: usize, elapsed: f64) -> Vec<String> {
    let mut lines: Vec<String> = result
        .conditions
        .iter()
        .map(|c| window_summary(c, episodes))
        .collect();
    let steps = total_steps(result);
    lines.push(format!(
        "{steps} steps in {elapsed:.1} s: {:.0} steps/s (all threads, physics included)",
        steps as f64 / elapsed
    ));
    lines
}
