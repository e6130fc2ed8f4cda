//! Errors of the experiment harness: bad configuration, a failing learner run, CSV files that
//! cannot be written or read.

use std::path::PathBuf;

use skillbus_learn::run::BoxError;

/// What went wrong while configuring, running, writing or reading an experiment.
#[derive(Debug, thiserror::Error)]
pub enum HarnessError {
    #[error("an experiment needs at least one condition")]
    NoConditions,
    #[error(
        "condition name {name:?} cannot name a file: use 1-64 letters, digits, '_', '-' or '.', \
         not starting with '.', and not \"summary\""
    )]
    BadConditionName { name: String },
    #[error("condition {name:?} is given twice")]
    DuplicateCondition { name: String },
    #[error(
        "an experiment needs at least one run and one episode (got {runs} runs × {episodes} episodes)"
    )]
    Empty { runs: usize, episodes: usize },
    #[error("shard {shard} has no runs: the experiment has {runs} runs, numbered 0..{runs}")]
    EmptyShard { shard: String, runs: usize },
    #[error("run {run} does not exist: the experiment has {runs} runs, numbered 0..{runs}")]
    RunOutOfRange { run: usize, runs: usize },
    #[error("cannot start {threads} worker threads")]
    ThreadPool {
        threads: usize,
        #[source]
        source: rayon::ThreadPoolBuildError,
    },
    #[error("condition {condition:?}, run {run} (seed {seed}) failed")]
    Run {
        condition: String,
        run: usize,
        seed: u64,
        #[source]
        source: BoxError,
    },
    #[error(
        "condition {condition:?}, run {run} (seed {seed}) reported {got} episodes, expected {expected}"
    )]
    EpisodeCount {
        condition: String,
        run: usize,
        seed: u64,
        expected: usize,
        got: usize,
    },
    #[error("{}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{}", path.display())]
    Csv {
        path: PathBuf,
        #[source]
        source: csv::Error,
    },
    #[error("{}: not a harness CSV: missing column {column:?}", path.display())]
    MissingColumn { path: PathBuf, column: &'static str },
    #[error("{}, line {line}, column {column:?}: {message}", path.display())]
    Parse {
        path: PathBuf,
        line: u64,
        column: &'static str,
        message: String,
    },
    #[error("{}: {message}", path.display())]
    Condition { path: PathBuf, message: String },
}
