//! skillbus-experiments: the experiment harness — N independent runs × E episodes of one or
//! more learners ("conditions") in parallel, with reproducible seeds, a progress bar, per-episode CSVs and a summary CSV with
//! 95 % confidence intervals.
//!
//! The harness knows nothing about environments: a learner is anything implementing [`Learner`]
//! (or a closure given to [`Condition::from_fn`]) that, given a [`RunContext`] (run index, seed,
//! episode count), runs its episodes and reports each one through a callback.
//!
//! ```no_run
//! use skillbus_experiments::{Condition, EpisodeRecord, HarnessConfig, RunContext};
//!
//! let flat = Condition::from_fn("flat", |ctx: RunContext, emit: &mut dyn FnMut(EpisodeRecord)| {
//!     for e in 0..ctx.episodes {
//!         emit(EpisodeRecord::new(-(100.0 / (e as f64 + 1.0)), 100));
//!     }
//!     Ok::<(), std::io::Error>(())
//! });
//! let cfg = HarnessConfig::new(10, 100).base_seed(7);
//! let result = skillbus_experiments::run_experiment(&[flat], &cfg)?;
//! let written = result.write_csv("results/pinball")?;
//! println!("{}", written.summary.display());
//! # Ok::<(), skillbus_experiments::HarnessError>(())
//! ```
//!
//! Files written by [`ExperimentResult::write_csv`] (formats in [`format`](mod@format)):
//! `DIR/<condition>.csv` (one row per run and episode) and `DIR/summary.csv` (one row per
//! condition and episode). [`read_summary`] and [`read_episodes`] read them back.
//!
//! The harness does file I/O and draws a progress bar: that is its job. It never touches the bus.
//! Nor do the in-process commands' files ([`files`]: trajectories, libraries, parameters, skill
//! trees), CST on them ([`segment`]) and Playroom sample trajectories ([`samples`]).

mod compare;
mod csv_text;
mod error;
mod experiment_error;
pub mod files;
pub mod format;
pub mod merge;
mod output;
mod progress;
mod read;
pub mod report;
mod run;
pub mod samples;
pub mod segment;
mod start;
pub mod studies;
pub mod tests_csv;
pub mod trajectory_csv;
pub mod windows;
mod write;

pub use compare::{WindowTest, compare_windows, read_condition};
pub use csv_text::CsvText;
pub use error::HarnessError;
pub use experiment_error::{Context, ExperimentError};
pub use format::EpisodeRow;
pub use merge::{MergeError, Merged, Shard, merge};
pub use output::{summary_lines, total_steps, window_summary, write_results};
pub use progress::Progress;
pub use read::{is_summary_csv, read_episodes, read_summary};
pub use run::{
    ConditionResult, ExperimentResult, HarnessConfig, RunResult, Written, run_experiment,
};
pub use start::StartReport;
pub use write::{write_episodes, write_summary};
// The learner interface and the statistics, so that one import serves an experiment.
pub use skillbus_learn::run::{
    BoxError, Condition, EpisodeRecord, FnLearner, Learner, RunContext, run_seed, splitmix64_mix,
};
pub use skillbus_stats::{
    PairedTest, Stats, SummaryRow, WelchTest, median, paired, smaller_spread, summarize, t_cdf,
    t_quantile, welch,
};
