//! Shards of one experiment (`--shard I/N`, run on other machines by a batch engine) merged
//! back into the results of one run: the per-condition CSVs with every run, in run order, and
//! the summary recomputed from them, so the files are byte for byte those of a single run.

use std::collections::BTreeMap;
use std::fmt;
use std::path::{Path, PathBuf};
use std::str::FromStr;

use crate::format::{EPISODE_COLUMNS, SUMMARY_FILE};
use crate::read::{is_summary_csv, read_summary};
use crate::{ConditionResult, ExperimentResult, HarnessError, RunResult, compare::read_condition};

/// Shard `index` of `count`: the runs `r` with `r % count == index`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

impl Shard {
    /// Whether run `run` belongs to this shard.
    #[must_use]
    pub fn has(self, run: usize) -> bool {
        run % self.count == self.index
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl FromStr for Shard {
    type Err = String;

    /// `I/N` with `0 ≤ I < N`.
    fn from_str(s: &str) -> Result<Shard, String> {
        let bad = || format!("{s:?} is not a shard: write I/N with 0 ≤ I < N, e.g. 0/4");
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let (index, count) = (
            i.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        );
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }
}

/// Why shards cannot be merged.
#[derive(Debug, thiserror::Error)]
pub enum MergeError {
    #[error("no per-episode CSVs in {}", dirs.iter().map(|d| d.display().to_string()).collect::<Vec<_>>().join(", "))]
    Empty { dirs: Vec<PathBuf> },
    #[error(
        "condition {condition:?}, run {run} is in both {} and {} (the same shard given twice?)",
        first.display(), second.display()
    )]
    DuplicateRun {
        condition: String,
        run: usize,
        first: PathBuf,
        second: PathBuf,
    },
    #[error("condition {condition:?} lacks runs {missing:?} of 0..{runs} (a shard missing?)")]
    MissingRuns {
        condition: String,
        runs: usize,
        missing: Vec<usize>,
    },
    #[error("condition {condition:?}: run {run} has {got} episodes, run {first} has {expected}")]
    Episodes {
        condition: String,
        run: usize,
        got: usize,
        first: usize,
        expected: usize,
    },
    #[error(transparent)]
    Read(#[from] HarnessError),
}

/// What [`merge`] found: the experiment's result, and the files it left out: a study's own
/// files (`tests.csv`, `trees.csv`, its figures) are not merged; those computed over all runs
/// are computed again from the merged folder, e.g. `tests.csv` with `skillbus compare`.
#[derive(Debug, Clone, PartialEq)]
pub struct Merged {
    pub result: ExperimentResult,
    pub left_out: Vec<PathBuf>,
}

/// Reads every shard folder's per-episode CSVs and combines each condition's runs.
///
/// Conditions keep the order of the first folder's `summary.csv` (then names in order). Every
/// run `0..R` of a condition must be in exactly one folder, and all runs must have as many
/// episodes.
///
/// # Errors
/// A file that cannot be read, no results, a run twice or missing, or runs of unequal length.
pub fn merge(dirs: &[PathBuf]) -> Result<Merged, MergeError> {
    let mut conditions: BTreeMap<String, Vec<(RunResult, PathBuf)>> = BTreeMap::new();
    let mut order: Vec<String> = Vec::new();
    let mut left_out = Vec::new();
    for dir in dirs {
        let mut files = csv_files(dir)?;
        files.sort();
        for path in files {
            if is_summary_csv(&path) {
                if path.file_name().is_some_and(|n| n == SUMMARY_FILE) {
                    for row in read_summary(&path)? {
                        if !order.contains(&row.condition) {
                            order.push(row.condition);
                        }
                    }
                }
                continue;
            }
            if !is_episode_csv(&path) {
                if !is_curves(&path) {
                    left_out.push(path);
                }
                continue;
            }
            let c = read_condition(&path)?;
            let runs = conditions.entry(c.name.clone()).or_default();
            for r in c.runs {
                if let Some((_, first)) = runs.iter().find(|(x, _)| x.run == r.run) {
                    return Err(MergeError::DuplicateRun {
                        condition: c.name,
                        run: r.run,
                        first: first.clone(),
                        second: path.clone(),
                    });
                }
                runs.push((r, path.clone()));
            }
        }
    }
    if conditions.is_empty() {
        return Err(MergeError::Empty {
            dirs: dirs.to_vec(),
        });
    }
    for name in conditions.keys() {
        if !order.contains(name) {
            order.push(name.clone());
        }
    }
    let mut result = ExperimentResult {
        base_seed: 0,
        episodes: 0,
        conditions: Vec::new(),
    };
    for name in order {
        let Some(mut runs) = conditions.remove(&name) else {
            continue;
        };
        runs.sort_by_key(|(r, _)| r.run);
        let count = runs.last().map_or(0, |(r, _)| r.run + 1);
        let missing: Vec<usize> = (0..count)
            .filter(|k| !runs.iter().any(|(r, _)| r.run == *k))
            .collect();
        if !missing.is_empty() {
            return Err(MergeError::MissingRuns {
                condition: name,
                runs: count,
                missing,
            });
        }
        let expected = runs[0].0.episodes.len();
        if let Some((r, _)) = runs.iter().find(|(r, _)| r.episodes.len() != expected) {
            return Err(MergeError::Episodes {
                condition: name,
                run: r.run,
                got: r.episodes.len(),
                first: runs[0].0.run,
                expected,
            });
        }
        result.episodes = result.episodes.max(expected);
        result.conditions.push(ConditionResult {
            name,
            runs: runs.into_iter().map(|(r, _)| r).collect(),
        });
    }
    Ok(Merged { result, left_out })
}

fn csv_files(dir: &Path) -> Result<Vec<PathBuf>, HarnessError> {
    let io = |source| HarnessError::Io {
        path: dir.to_owned(),
        source,
    };
    let mut files = Vec::new();
    for entry in std::fs::read_dir(dir).map_err(io)? {
        let path = entry.map_err(io)?.path();
        if path.is_file() {
            files.push(path);
        }
    }
    Ok(files)
}

/// Whether `path` is the harness's learning-curve figure (drawn again for the merged folder).
fn is_curves(path: &Path) -> bool {
    let stem = crate::report::curves_stem(&path.with_file_name(SUMMARY_FILE));
    ["png", "svg"]
        .iter()
        .any(|ext| stem.with_extension(ext) == path)
}

/// Whether `path` is a CSV whose header is the per-episode format's.
fn is_episode_csv(path: &Path) -> bool {
    path.extension().is_some_and(|e| e == "csv")
        && std::fs::read_to_string(path).is_ok_and(|text| {
            text.lines()
                .next()
                .is_some_and(|header| header.split(',').eq(EPISODE_COLUMNS))
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_parse_and_split_the_runs() {
        let s: Shard = "1/3".parse().unwrap();
        assert_eq!(s, Shard { index: 1, count: 3 });
        assert_eq!((0..7).filter(|&r| s.has(r)).collect::<Vec<_>>(), [1, 4]);
        assert_eq!(s.to_string(), "1/3");
        for bad in ["3/3", "1", "a/2", "0/0", "-1/2"] {
            assert!(bad.parse::<Shard>().is_err(), "{bad}");
        }
    }
}
