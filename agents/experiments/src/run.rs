//! Running an experiment: every (condition, run) pair in parallel on a rayon pool, one progress
//! bar over all episodes, results collected in run order.

use std::ops::Range;
use std::path::{Path, PathBuf};

use indicatif::ProgressBar;
use rayon::prelude::*;

use crate::error::HarnessError;
use crate::format::{self, EpisodeRow};
use crate::progress::{self, Progress};
use crate::write::{write_episodes, write_summary};
use skillbus_learn::run::run_seed;
use skillbus_learn::run::{Condition, EpisodeRecord, RunContext};

use crate::merge::Shard;
use skillbus_stats::{Stats, SummaryRow, summarize};

/// How many runs and episodes, which seeds, and how to show progress.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct HarnessConfig {
    /// Independent runs per condition.
    pub runs: usize,
    /// Episodes per run.
    pub episodes: usize,
    /// Every run's seed is derived from this ([`run_seed`](super::run_seed)).
    pub base_seed: u64,
    /// Run only this run index (to reproduce run k exactly, alone); `None` runs all.
    pub only_run: Option<usize>,
    /// Run only this shard's runs (`run % count == index`), for a batch engine to run the
    /// shards elsewhere and [`crate::merge`] to combine them.
    pub shard: Option<Shard>,
    /// Worker threads; `None` uses rayon's global pool (one per core, or `RAYON_NUM_THREADS`).
    pub threads: Option<usize>,
    pub progress: Progress,
}

impl HarnessConfig {
    /// `runs` × `episodes` with base seed 0, all runs, the global pool and an automatic bar.
    #[must_use]
    pub fn new(runs: usize, episodes: usize) -> Self {
        Self {
            runs,
            episodes,
            base_seed: 0,
            only_run: None,
            shard: None,
            threads: None,
            progress: Progress::Auto,
        }
    }

    /// Sets the base seed.
    #[must_use]
    pub fn base_seed(mut self, seed: u64) -> Self {
        self.base_seed = seed;
        self
    }

    /// Runs only run `run` (its seed is the same as in the full experiment).
    #[must_use]
    pub fn only_run(mut self, run: Option<usize>) -> Self {
        self.only_run = run;
        self
    }

    /// Runs only the runs of `shard` (their seeds are the same as in the full experiment).
    #[must_use]
    pub fn shard(mut self, shard: Option<Shard>) -> Self {
        self.shard = shard;
        self
    }

    /// Sets the number of worker threads.
    #[must_use]
    pub fn threads(mut self, threads: Option<usize>) -> Self {
        self.threads = threads;
        self
    }

    /// Sets the progress bar mode.
    #[must_use]
    pub fn progress(mut self, progress: Progress) -> Self {
        self.progress = progress;
        self
    }
}

/// The episodes of one run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunResult {
    pub run: usize,
    pub seed: u64,
    pub episodes: Vec<EpisodeRecord>,
}

impl RunResult {
    /// The mean return over the episodes `window` (those the run has), `None` if it has none.
    #[must_use]
    pub fn window_mean(&self, window: &Range<usize>) -> Option<f64> {
        let eps = self
            .episodes
            .get(window.start..window.end.min(self.episodes.len()))?;
        (!eps.is_empty()).then(|| eps.iter().map(|x| x.ret).sum::<f64>() / eps.len() as f64)
    }
}

/// All runs of one condition, in run order.
#[derive(Debug, Clone, PartialEq)]
pub struct ConditionResult {
    pub name: String,
    pub runs: Vec<RunResult>,
}

impl ConditionResult {
    /// Per-episode statistics of the return across runs.
    #[must_use]
    pub fn summary(&self) -> Vec<SummaryRow> {
        let episodes = self
            .runs
            .iter()
            .map(|r| r.episodes.len())
            .max()
            .unwrap_or(0);
        (0..episodes)
            .map(|e| {
                let values: Vec<f64> = self
                    .runs
                    .iter()
                    .filter_map(|r| r.episodes.get(e).map(|x| x.ret))
                    .collect();
                SummaryRow::new(&self.name, e as u64, summarize(&values))
            })
            .collect()
    }

    /// Statistics across runs of each run's mean return over the episodes `window` (e.g. the
    /// first or last ten): the runs are the independent samples. Runs with no episode in the
    /// window are left out.
    #[must_use]
    pub fn window_stats(&self, window: Range<usize>) -> Stats {
        summarize(&self.window_means(window))
    }

    /// Each run's mean return over the episodes `window` (runs with none in it left out).
    #[must_use]
    pub fn window_means(&self, window: Range<usize>) -> Vec<f64> {
        self.runs
            .iter()
            .filter_map(|r| r.window_mean(&window))
            .collect()
    }

    /// The rows of this condition's per-episode CSV.
    #[must_use]
    pub fn rows(&self) -> Vec<EpisodeRow> {
        self.runs
            .iter()
            .flat_map(|r| {
                r.episodes.iter().enumerate().map(|(e, x)| EpisodeRow {
                    condition: self.name.clone(),
                    run: r.run,
                    seed: r.seed,
                    episode: e as u64,
                    ret: x.ret,
                    steps: x.steps,
                    options_used: x.options_used.clone(),
                })
            })
            .collect()
    }
}

/// Everything an experiment produced, conditions in the order given.
#[derive(Debug, Clone, PartialEq)]
pub struct ExperimentResult {
    pub base_seed: u64,
    pub episodes: usize,
    pub conditions: Vec<ConditionResult>,
}

/// The files [`ExperimentResult::write_csv`] wrote.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Written {
    /// One per-episode CSV per condition, in condition order.
    pub episodes: Vec<PathBuf>,
    /// The combined summary CSV.
    pub summary: PathBuf,
}

impl ExperimentResult {
    /// The combined summary of every condition.
    #[must_use]
    pub fn summary(&self) -> Vec<SummaryRow> {
        self.conditions.iter().flat_map(|c| c.summary()).collect()
    }

    /// The result of the condition called `name`.
    #[must_use]
    pub fn condition(&self, name: &str) -> Option<&ConditionResult> {
        self.conditions.iter().find(|c| c.name == name)
    }

    /// Writes `dir/<condition>.csv` for every condition and `dir/summary.csv` (creating `dir`),
    /// replacing files of the same names.
    ///
    /// # Errors
    /// [`HarnessError::Io`] or [`HarnessError::Csv`] naming the file that could not be written.
    pub fn write_csv(&self, dir: impl AsRef<Path>) -> Result<Written, HarnessError> {
        let dir = dir.as_ref();
        std::fs::create_dir_all(dir).map_err(|source| HarnessError::Io {
            path: dir.to_owned(),
            source,
        })?;
        let mut episodes = Vec::with_capacity(self.conditions.len());
        for c in &self.conditions {
            let path = dir.join(format::episodes_file(&c.name));
            write_episodes(&path, &c.rows())?;
            episodes.push(path);
        }
        let summary = dir.join(format::SUMMARY_FILE);
        write_summary(&summary, &self.summary())?;
        Ok(Written { episodes, summary })
    }
}

fn validate(conditions: &[Condition<'_>], cfg: &HarnessConfig) -> Result<(), HarnessError> {
    if conditions.is_empty() {
        return Err(HarnessError::NoConditions);
    }
    for (i, c) in conditions.iter().enumerate() {
        if !format::valid_condition_name(c.name()) {
            return Err(HarnessError::BadConditionName {
                name: c.name().to_owned(),
            });
        }
        if conditions[..i].iter().any(|d| d.name() == c.name()) {
            return Err(HarnessError::DuplicateCondition {
                name: c.name().to_owned(),
            });
        }
    }
    if cfg.runs == 0 || cfg.episodes == 0 {
        return Err(HarnessError::Empty {
            runs: cfg.runs,
            episodes: cfg.episodes,
        });
    }
    if let Some(shard) = cfg.shard
        && shard.index >= cfg.runs
    {
        return Err(HarnessError::EmptyShard {
            shard: shard.to_string(),
            runs: cfg.runs,
        });
    }
    if let Some(run) = cfg.only_run
        && run >= cfg.runs
    {
        return Err(HarnessError::RunOutOfRange {
            run,
            runs: cfg.runs,
        });
    }
    Ok(())
}

/// Runs one (condition, run) pair.
fn run_one(
    condition: &Condition<'_>,
    run: usize,
    cfg: &HarnessConfig,
    bar: &ProgressBar,
) -> Result<RunResult, HarnessError> {
    let seed = run_seed(cfg.base_seed, run as u64);
    let ctx = RunContext {
        run,
        seed,
        episodes: cfg.episodes,
    };
    let mut episodes = Vec::with_capacity(cfg.episodes);
    let mut on_episode = |record: EpisodeRecord| {
        episodes.push(record);
        bar.inc(1);
    };
    condition
        .learner()
        .run(ctx, &mut on_episode)
        .map_err(|source| HarnessError::Run {
            condition: condition.name().to_owned(),
            run,
            seed,
            source,
        })?;
    if episodes.len() != cfg.episodes {
        return Err(HarnessError::EpisodeCount {
            condition: condition.name().to_owned(),
            run,
            seed,
            expected: cfg.episodes,
            got: episodes.len(),
        });
    }
    Ok(RunResult {
        run,
        seed,
        episodes,
    })
}

/// Runs every condition `cfg.runs` times (or only `cfg.only_run`) for `cfg.episodes` episodes,
/// all (condition, run) pairs in parallel. Run k of every condition gets seed
/// `run_seed(cfg.base_seed, k)`; results do not depend on the number of threads.
///
/// After a run fails no new run is started, and the first failure is returned.
///
/// # Errors
/// A bad configuration (no conditions, a bad or duplicate name, zero runs or episodes, `only_run`
/// out of range), a failing run ([`HarnessError::Run`]) or a run reporting the wrong number of
/// episodes ([`HarnessError::EpisodeCount`]).
pub fn run_experiment(
    conditions: &[Condition<'_>],
    cfg: &HarnessConfig,
) -> Result<ExperimentResult, HarnessError> {
    validate(conditions, cfg)?;
    let runs: Vec<usize> = match (cfg.only_run, cfg.shard) {
        (Some(k), _) => vec![k],
        (None, Some(shard)) => (0..cfg.runs).filter(|&r| shard.has(r)).collect(),
        (None, None) => (0..cfg.runs).collect(),
    };
    let jobs: Vec<(usize, usize)> = (0..conditions.len())
        .flat_map(|c| runs.iter().map(move |&r| (c, r)))
        .collect();
    let label = conditions
        .iter()
        .map(|c| c.name())
        .collect::<Vec<_>>()
        .join(",");
    let bar = progress::bar((jobs.len() * cfg.episodes) as u64, cfg.progress, &label);
    let work = || {
        jobs.par_iter()
            .map(|&(c, run)| run_one(&conditions[c], run, cfg, &bar))
            .collect::<Result<Vec<RunResult>, HarnessError>>()
    };
    let results = match cfg.threads {
        Some(threads) => rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|source| HarnessError::ThreadPool { threads, source })?
            .install(work),
        None => work(),
    };
    let results = match results {
        Ok(r) => {
            bar.finish();
            r
        }
        Err(e) => {
            bar.abandon();
            return Err(e);
        }
    };
    let mut results = results.into_iter();
    let conditions = conditions
        .iter()
        .map(|c| ConditionResult {
            name: c.name().to_owned(),
            runs: results.by_ref().take(runs.len()).collect(),
        })
        .collect();
    Ok(ExperimentResult {
        base_seed: cfg.base_seed,
        episodes: cfg.episodes,
        conditions,
    })
}

#[cfg(test)]
mod tests {
    use std::sync::atomic::{AtomicUsize, Ordering};

    use super::*;
    use crate::BoxError;

    /// A fake learner whose returns are a pure function of (seed, episode).
    fn fake(ctx: RunContext, emit: &mut dyn FnMut(EpisodeRecord)) -> Result<(), BoxError> {
        for e in 0..ctx.episodes {
            let noise = (ctx.seed.rotate_left(e as u32) % 100) as f64;
            emit(
                EpisodeRecord::new(-1000.0 / (e as f64 + 1.0) - noise, 10 + e as u64)
                    .with_options(vec![("o1".to_owned(), e as u32)]),
            );
        }
        Ok(())
    }

    fn quiet(runs: usize, episodes: usize) -> HarnessConfig {
        HarnessConfig::new(runs, episodes)
            .base_seed(99)
            .progress(Progress::Hidden)
    }

    #[test]
    fn runs_every_condition_and_run_with_derived_seeds() {
        let conds = [Condition::from_fn("a", fake), Condition::from_fn("b", fake)];
        let r = run_experiment(&conds, &quiet(4, 6)).unwrap();
        assert_eq!(r.conditions.len(), 2);
        for c in &r.conditions {
            assert_eq!(c.runs.len(), 4);
            for (k, run) in c.runs.iter().enumerate() {
                assert_eq!(run.run, k);
                assert_eq!(run.seed, run_seed(99, k as u64));
                assert_eq!(run.episodes.len(), 6);
            }
        }
        // Same learner, same seeds: the conditions are paired run by run.
        assert_eq!(r.conditions[0].runs, r.conditions[1].runs);
        assert_eq!(r.summary().len(), 12);
    }

    #[test]
    fn only_run_reproduces_that_run_exactly() {
        let conds = [Condition::from_fn("a", fake)];
        let all = run_experiment(&conds, &quiet(5, 8)).unwrap();
        let three = run_experiment(&conds, &quiet(5, 8).only_run(Some(3))).unwrap();
        assert_eq!(
            three.conditions[0].runs,
            vec![all.conditions[0].runs[3].clone()]
        );
        let err = run_experiment(&conds, &quiet(5, 8).only_run(Some(5))).unwrap_err();
        assert!(matches!(
            err,
            HarnessError::RunOutOfRange { run: 5, runs: 5 }
        ));
    }

    #[test]
    fn results_do_not_depend_on_thread_count() {
        let conds = [Condition::from_fn("a", fake), Condition::from_fn("b", fake)];
        let one = run_experiment(&conds, &quiet(6, 5).threads(Some(1))).unwrap();
        let two = run_experiment(&conds, &quiet(6, 5).threads(Some(2))).unwrap();
        assert_eq!(one, two);
    }

    #[test]
    fn summary_matches_direct_statistics() {
        let conds = [Condition::from_fn("a", fake)];
        let r = run_experiment(&conds, &quiet(7, 3)).unwrap();
        let s = r.summary();
        for (e, row) in s.iter().enumerate() {
            let values: Vec<f64> = r.conditions[0]
                .runs
                .iter()
                .map(|x| x.episodes[e].ret)
                .collect();
            assert_eq!(row.episode, e as u64);
            assert_eq!(row.n, 7);
            assert_eq!(row.mean, summarize(&values).mean);
            assert!(row.ci95 > 0.0);
        }
    }

    #[test]
    fn window_stats_average_within_runs_first() {
        let c = ConditionResult {
            name: "w".to_owned(),
            runs: (0..3)
                .map(|k| RunResult {
                    run: k,
                    seed: 0,
                    episodes: (0..4)
                        .map(|e| EpisodeRecord::new(f64::from(k as u32 * 10 + e), 1))
                        .collect(),
                })
                .collect(),
        };
        // Run means over episodes 2..4: 2.5, 12.5, 22.5.
        let s = c.window_stats(2..4);
        assert_eq!(s.n, 3);
        assert!((s.mean - 12.5).abs() < 1e-12);
        assert!((s.sd - 10.0).abs() < 1e-12);
        assert_eq!(c.window_stats(10..20).n, 0);
    }

    #[test]
    fn a_failing_run_is_reported_with_its_condition_run_and_seed() {
        let fails = |ctx: RunContext, emit: &mut dyn FnMut(EpisodeRecord)| {
            if ctx.run == 2 {
                return Err(std::io::Error::other("simulator exploded"));
            }
            for _ in 0..ctx.episodes {
                emit(EpisodeRecord::new(0.0, 1));
            }
            Ok(())
        };
        let conds = [
            Condition::from_fn("ok", fake),
            Condition::from_fn("bad", fails),
        ];
        let err = run_experiment(&conds, &quiet(4, 2)).unwrap_err();
        match &err {
            HarnessError::Run {
                condition,
                run,
                seed,
                source,
            } => {
                assert_eq!((condition.as_str(), *run), ("bad", 2));
                assert_eq!(*seed, run_seed(99, 2));
                assert_eq!(source.to_string(), "simulator exploded");
            }
            other => panic!("{other:?}"),
        }
        assert!(err.to_string().contains("\"bad\", run 2"));
    }

    #[test]
    fn wrong_episode_count_is_an_error() {
        let short = |ctx: RunContext, emit: &mut dyn FnMut(EpisodeRecord)| {
            for _ in 1..ctx.episodes {
                emit(EpisodeRecord::new(0.0, 1));
            }
            Ok::<(), BoxError>(())
        };
        let err = run_experiment(&[Condition::from_fn("s", short)], &quiet(1, 3)).unwrap_err();
        assert!(matches!(
            err,
            HarnessError::EpisodeCount {
                expected: 3,
                got: 2,
                ..
            }
        ));
    }

    #[test]
    fn bad_configurations_are_refused() {
        let bad = |name: &str| run_experiment(&[Condition::from_fn(name, fake)], &quiet(1, 1));
        assert!(matches!(
            bad("a/b"),
            Err(HarnessError::BadConditionName { .. })
        ));
        assert!(matches!(
            bad("summary"),
            Err(HarnessError::BadConditionName { .. })
        ));
        let dup = [Condition::from_fn("x", fake), Condition::from_fn("x", fake)];
        assert!(matches!(
            run_experiment(&dup, &quiet(1, 1)),
            Err(HarnessError::DuplicateCondition { .. })
        ));
        assert!(matches!(
            run_experiment(&[], &quiet(1, 1)),
            Err(HarnessError::NoConditions)
        ));
        let one = [Condition::from_fn("x", fake)];
        assert!(matches!(
            run_experiment(&one, &quiet(0, 1)),
            Err(HarnessError::Empty { .. })
        ));
    }

    /// A learner implementing the trait directly, with shared read-only configuration.
    struct Counting {
        calls: AtomicUsize,
        ret: f64,
    }

    impl crate::Learner for Counting {
        fn run(
            &self,
            ctx: RunContext,
            on_episode: &mut dyn FnMut(EpisodeRecord),
        ) -> Result<(), BoxError> {
            self.calls.fetch_add(1, Ordering::Relaxed);
            for _ in 0..ctx.episodes {
                on_episode(EpisodeRecord::new(self.ret, 1));
            }
            Ok(())
        }
    }

    #[test]
    fn trait_learners_run_once_per_run() {
        let learner = Counting {
            calls: AtomicUsize::new(0),
            ret: 2.0,
        };
        let conds = [Condition::new("t", &learner)];
        let r = run_experiment(&conds, &quiet(5, 2)).unwrap();
        drop(conds);
        assert_eq!(learner.calls.load(Ordering::Relaxed), 5);
        assert!(r.summary().iter().all(|s| s.mean == 2.0 && s.ci95 == 0.0));
    }
}
