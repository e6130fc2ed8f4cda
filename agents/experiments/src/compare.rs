//! Comparing two conditions window by window: each run's mean return over a window of episodes
//! is one sample, and Welch's test asks whether the first condition's mean is the larger; when
//! both ran on the same seeds, a paired t-test over the runs' differences asks the same; the
//! Brown–Forsythe test asks whether the first condition's runs spread less. Works
//! on results in memory and on per-episode CSVs read back, so conditions from different
//! experiments (say a probe's chaining agents against a baseline's flat agents with the same
//! seeds) can be compared.

use std::collections::BTreeMap;
use std::ops::Range;
use std::path::Path;

use crate::error::HarnessError;
use crate::read::read_episodes;
use crate::run::{ConditionResult, RunResult};
use skillbus_learn::run::EpisodeRecord;
use skillbus_stats::Stats;
use skillbus_stats::smaller_spread;
use skillbus_stats::{PairedTest, paired};
use skillbus_stats::{WelchTest, welch};

/// One window's comparison of condition `a` against condition `b`.
#[derive(Debug, Clone, PartialEq)]
pub struct WindowTest {
    /// Episodes, 0-based, end exclusive.
    pub window: Range<usize>,
    /// Statistics of the runs' window means.
    pub a: Stats,
    pub b: Stats,
    /// "a > b" (one-sided p in `p_greater`).
    pub test: WelchTest,
    /// "a's runs spread less than b's" (Brown–Forsythe; one-sided p in `p_greater`).
    pub spread: WelchTest,
    /// The same, paired run by run, when the two conditions ran on the same seeds (the runs
    /// with equal run numbers have equal seeds; at least two of them).
    pub paired: Option<PairedTest>,
}

/// Welch tests of `a` against `b` over each window; windows that are empty or in which either
/// condition has no run with an episode are skipped.
#[must_use]
pub fn compare_windows(
    a: &ConditionResult,
    b: &ConditionResult,
    windows: &[Range<usize>],
) -> Vec<WindowTest> {
    windows
        .iter()
        .filter(|w| w.start < w.end)
        .filter_map(|w| {
            let (x, y) = (a.window_means(w.clone()), b.window_means(w.clone()));
            if x.is_empty() || y.is_empty() {
                return None;
            }
            Some(WindowTest {
                window: w.clone(),
                a: a.window_stats(w.clone()),
                b: b.window_stats(w.clone()),
                test: welch(&x, &y),
                spread: smaller_spread(&x, &y),
                paired: same_seeds(a, b).and_then(|runs| {
                    let pairs: Vec<(f64, f64)> = runs
                        .iter()
                        .filter_map(|&(i, j)| {
                            Some((a.runs[i].window_mean(w)?, b.runs[j].window_mean(w)?))
                        })
                        .collect();
                    paired(&pairs)
                }),
            })
        })
        .collect()
}

/// The runs of `a` and `b` (indices into their `runs`) with the same run number, when every
/// such pair has the same seed; `None` when one does not (different seeds: nothing to pair).
fn same_seeds(a: &ConditionResult, b: &ConditionResult) -> Option<Vec<(usize, usize)>> {
    let mut out = Vec::new();
    for (i, r) in a.runs.iter().enumerate() {
        if let Some(j) = b.runs.iter().position(|s| s.run == r.run) {
            if b.runs[j].seed != r.seed {
                return None;
            }
            out.push((i, j));
        }
    }
    Some(out)
}

/// Reads one condition back from its per-episode CSV (`DIR/<condition>.csv`).
///
/// # Errors
/// As [`read_episodes`]; a file holding more than one condition or none, or a run whose
/// episodes are not numbered 0, 1, 2, … (a repeated or missing episode).
pub fn read_condition(path: impl AsRef<Path>) -> Result<ConditionResult, HarnessError> {
    let path = path.as_ref();
    let rows = read_episodes(path)?;
    let bad = |message: String| HarnessError::Condition {
        path: path.to_owned(),
        message,
    };
    let name = rows
        .first()
        .map(|r| r.condition.clone())
        .ok_or_else(|| bad("no episodes".to_owned()))?;
    if let Some(other) = rows.iter().find(|r| r.condition != name) {
        return Err(bad(format!(
            "holds conditions {name:?} and {:?}; give one condition's file",
            other.condition
        )));
    }
    let mut runs: BTreeMap<usize, (u64, Vec<(u64, EpisodeRecord)>)> = BTreeMap::new();
    for r in rows {
        let entry = runs.entry(r.run).or_insert((r.seed, Vec::new()));
        entry.1.push((
            r.episode,
            EpisodeRecord::new(r.ret, r.steps).with_options(r.options_used),
        ));
    }
    let mut out = Vec::with_capacity(runs.len());
    for (run, (seed, mut episodes)) in runs {
        episodes.sort_by_key(|(e, _)| *e);
        if let Some((i, (e, _))) = episodes
            .iter()
            .enumerate()
            .find(|(i, (e, _))| *e != *i as u64)
        {
            return Err(bad(format!(
                "run {run}: episode {e} where episode {i} was expected (episodes must be 0, 1, 2, … once each)"
            )));
        }
        out.push(RunResult {
            run,
            seed,
            episodes: episodes.into_iter().map(|(_, r)| r).collect(),
        });
    }
    Ok(ConditionResult { name, runs: out })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn condition(name: &str, runs: &[&[f64]]) -> ConditionResult {
        ConditionResult {
            name: name.to_owned(),
            runs: runs
                .iter()
                .enumerate()
                .map(|(run, rets)| RunResult {
                    run,
                    seed: run as u64,
                    episodes: rets.iter().map(|&r| EpisodeRecord::new(r, 10)).collect(),
                })
                .collect(),
        }
    }

    #[test]
    fn windows_are_tested_on_the_runs_means() {
        let a = condition(
            "a",
            &[&[0.0, 10.0, 12.0], &[0.0, 11.0, 13.0], &[1.0, 12.0, 14.0]],
        );
        let b = condition("b", &[&[0.0, 1.0, 2.0], &[1.0, 2.0, 3.0], &[0.0, 3.0, 4.0]]);
        let tests = compare_windows(&a, &b, &[0..1, 1..3, 2..2, 5..9]);
        assert_eq!(
            tests.len(),
            2,
            "the empty window and the one past the end are skipped"
        );
        let late = &tests[1];
        assert_eq!(late.window, 1..3);
        // Run means over episodes 1–2: a = 11, 12, 13; b = 1.5, 2.5, 3.5.
        assert!((late.a.mean - 12.0).abs() < 1e-12 && (late.b.mean - 2.5).abs() < 1e-12);
        assert_eq!(late.test, welch(&[11.0, 12.0, 13.0], &[1.5, 2.5, 3.5]));
        assert!(late.test.p_greater < 1e-3);
        assert!(tests[0].test.p_greater > 0.2, "{:?}", tests[0]);
    }

    #[test]
    fn runs_on_the_same_seeds_are_also_tested_in_pairs() {
        // b is a's runs less a consistent 1 with a run-to-run spread of 100s: paired, clear.
        let a = condition("a", &[&[100.0], &[301.0], &[2.0], &[700.0]]);
        let b = condition("b", &[&[99.5], &[300.0], &[0.5], &[699.0]]);
        let first = [0..1, 0..0];
        let t = &compare_windows(&a, &b, &first)[0];
        assert!(t.test.p_greater > 0.4, "{t:?}");
        let p = t.paired.unwrap();
        assert_eq!(p.n, 4);
        assert!(
            (p.mean_diff - 1.0).abs() < 1e-12 && p.p_greater < 0.01,
            "{p:?}"
        );
        let mut other = b.clone();
        other.runs[2].seed = 99;
        assert_eq!(
            compare_windows(&a, &other, &first)[0].paired,
            None,
            "seeds differ"
        );
        // Runs only one condition has are left out of the pairs.
        let mut fewer = b.clone();
        fewer.runs.truncate(3);
        assert_eq!(compare_windows(&a, &fewer, &first)[0].paired.unwrap().n, 3);
    }

    #[test]
    fn a_condition_is_read_back_from_its_csv() {
        let dir = tempfile::tempdir().unwrap();
        let write = |name: &str, text: &str| {
            let p = dir.path().join(name);
            std::fs::write(&p, text).unwrap();
            p
        };
        let head = "condition,run,seed,episode,return,steps,options\n";
        let ok = write(
            "flat.csv",
            &format!("{head}flat,1,7,1,-3,30,\nflat,1,7,0,-5,50,o0:2\nflat,0,9,0,-1,10,\n"),
        );
        let c = read_condition(&ok).unwrap();
        assert_eq!(c.name, "flat");
        assert_eq!(c.runs.len(), 2);
        assert_eq!((c.runs[1].run, c.runs[1].seed), (1, 7));
        let rets: Vec<f64> = c.runs[1].episodes.iter().map(|e| e.ret).collect();
        assert_eq!(rets, [-5.0, -3.0], "episodes in order");
        assert_eq!(c.runs[1].episodes[0].options_used, [("o0".to_owned(), 2)]);

        let gap = write(
            "gap.csv",
            &format!("{head}flat,0,9,0,-1,10,\nflat,0,9,2,-1,10,\n"),
        );
        let msg = read_condition(&gap).unwrap_err().to_string();
        assert!(
            msg.contains("gap.csv") && msg.contains("episode 2 where episode 1"),
            "{msg}"
        );
        let two = write(
            "two.csv",
            &format!("{head}flat,0,9,0,-1,10,\ngiven,0,9,0,-1,10,\n"),
        );
        let msg = read_condition(&two).unwrap_err().to_string();
        assert!(msg.contains("\"flat\" and \"given\""), "{msg}");
        let empty = write("empty.csv", head);
        assert!(
            read_condition(&empty)
                .unwrap_err()
                .to_string()
                .contains("no episodes")
        );
    }
}
