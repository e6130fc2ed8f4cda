//! `given-first-steps.csv`: where each given agent's first episode spent its steps — primitive
//! steps outside every given option's initiation set, primitive steps inside one, steps under
//! options — and how many option executions failed, one row per run, with a printed summary.
//! It shows why a given agent starts where it does (seed §3.4: "an initial episode return far
//! greater than the average solution eventually learned by agents that start without options").

use std::path::{Path, PathBuf};

use super::Result;
use skillbus_chaining::StepSplit;

use super::write_text;
use crate::CsvText;
use crate::format::GIVEN_FIRST_STEPS_COLUMNS;

/// One given run's first episode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FirstSteps {
    pub run: usize,
    pub ret: f64,
    pub steps: u64,
    pub split: StepSplit,
}

/// Writes `DIR/given-first-steps.csv` (rows sorted by run) and adds the summary line to `lines`.
pub fn write_first_steps(
    rows: &mut [FirstSteps],
    dir: &Path,
    lines: &mut Vec<String>,
) -> Result<PathBuf> {
    rows.sort_by_key(|r| r.run);
    let mut t = CsvText::new(&GIVEN_FIRST_STEPS_COLUMNS);
    for r in rows.iter() {
        let s = &r.split;
        t.row([
            r.run.to_string(),
            format!("{:.1}", r.ret),
            r.steps.to_string(),
            s.outside.to_string(),
            s.inside.to_string(),
            s.options.to_string(),
            s.executions.to_string(),
            s.failures.to_string(),
        ]);
    }
    let path = dir.join("given-first-steps.csv");
    write_text(&path, &t.finish()?)?;
    lines.extend(summary(rows));
    Ok(path)
}

/// The share of all first-episode steps in each kind, over every run.
fn summary(rows: &[FirstSteps]) -> Option<String> {
    let total: u64 = rows.iter().map(|r| r.steps).sum();
    if total == 0 {
        return None;
    }
    let share = |f: fn(&StepSplit) -> u64| {
        100.0 * rows.iter().map(|r| f(&r.split)).sum::<u64>() as f64 / total as f64
    };
    let executions: u32 = rows.iter().map(|r| r.split.executions).sum();
    let failures: u32 = rows.iter().map(|r| r.split.failures).sum();
    Some(format!(
        "given, episode 1: {total} steps over {} runs, {:.1} % primitive outside every set, \
         {:.1} % primitive inside one, {:.1} % under options ({executions} executions, \
         {failures} failed)",
        rows.len(),
        share(|s| s.outside),
        share(|s| s.inside),
        share(|s| s.options),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(run: usize, outside: u64, inside: u64, options: u64, failures: u32) -> FirstSteps {
        FirstSteps {
            run,
            ret: -1.5,
            steps: outside + inside + options,
            split: StepSplit {
                outside,
                inside,
                options,
                executions: 4,
                failures,
            },
        }
    }

    #[test]
    fn rows_sorted_and_shares_over_all_steps() {
        let dir = tempfile::tempdir().unwrap();
        let mut rows = vec![row(1, 600, 0, 200, 1), row(0, 100, 50, 50, 3)];
        let path = write_first_steps(&mut rows, dir.path(), &mut Vec::new()).unwrap();
        assert_eq!(
            std::fs::read_to_string(path).unwrap(),
            "run,return,steps,outside,inside,options,executions,failures\n\
             0,-1.5,200,100,50,50,4,3\n\
             1,-1.5,800,600,0,200,4,1\n"
        );
        assert_eq!(
            summary(&rows).unwrap(),
            "given, episode 1: 1000 steps over 2 runs, 70.0 % primitive outside every set, \
             5.0 % primitive inside one, 25.0 % under options (8 executions, 4 failed)"
        );
        assert!(summary(&[]).is_none());
    }
}
