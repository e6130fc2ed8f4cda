//! Flat agents, skill-chaining agents and agents given
//! pre-learned options on one Pinball table, side by side (seed §3.4, Fig. 3.4 and 3.7), plus
//! Welch tests between the conditions and the figures of one sample run (Fig. 3.5, 3.6).
//!
//! The given options of run k are those skill chaining learns in `--prelearn` episodes with
//! run k's seed: exactly what run k of the chaining condition ends with when `--prelearn`
//! equals `--episodes` (then they are taken from it rather than learned again). The given
//! agents learn a fresh task policy over them on a fresh table, creating no options of their
//! own; by default they get only the options whose initiation sets have converged (the skills
//! the run announced; `--given-options all` hands over the ones still learning too).

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use super::Result;
use crate::ExperimentError;
use crate::{
    Condition, EpisodeRecord, ExperimentResult, RunContext, compare_windows, run_experiment,
};
use skillbus_chaining::{ChainingAgent, ChainingConfig, ChainingError, LearnedOptions};
use skillbus_learn::FlatLearner;
use skillbus_sim::pinball::{Pinball, PinballConfig, PinballOptions, Rules};
use skillbus_wire::Env;

use super::chaining_figures::{Sample, draw_sample};
use super::chaining_trees::{TreeRow, write_trees};
use super::given_steps::{FirstSteps, write_first_steps};
use super::starts::write_starts;
use super::write_text;
use crate::CsvText;
use crate::HarnessConfig;
use crate::tests_csv::{TESTS_COLUMNS, test_line, test_row};

/// Which of a chaining run's options the given condition gets.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GivenOptions {
    /// Those whose initiation sets have converged: the skills the run announced.
    Converged,
    /// Every option, also those still gestating or learning their sets.
    All,
}

/// The experiment's conditions.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Which {
    Flat,
    Chaining,
    Given,
}

/// A fresh table for one run.
pub fn table_env(table: &PinballConfig, rules: Rules, seed: u64) -> Pinball {
    Pinball::new(
        table.clone(),
        PinballOptions {
            rules,
            seed,
            max_steps: None,
        },
    )
}

/// Skill chaining for `episodes` episodes with run seed `seed`, reporting each to `emit`; the
/// last episode is traced into `sample` when given.
fn chain(
    table: &PinballConfig,
    rules: Rules,
    cfg: ChainingConfig,
    seed: u64,
    episodes: usize,
    emit: &mut dyn FnMut(EpisodeRecord),
    sample: Option<&Mutex<Option<Sample>>>,
) -> std::result::Result<ChainingAgent, ChainingError> {
    let mut env = table_env(table, rules, seed);
    let mut agent = ChainingAgent::new(env.spec(), cfg, seed)?;
    for e in 0..episodes {
        let trace = sample.is_some() && e + 1 == episodes;
        let report = agent.episode(&mut env, None, trace)?;
        if let (Some(slot), Some(path)) = (sample, report.trace) {
            let s = Sample::capture(
                &agent,
                path,
                env.spec().geometry.clone().unwrap_or_default(),
            );
            if let Ok(mut guard) = slot.lock() {
                *guard = Some(s);
            }
        }
        emit(report.record);
    }
    Ok(agent)
}

/// The flat, chaining and given conditions on one table, for this experiment and others that
/// run them beside their own (`pinball-cst-agents`).
#[derive(Debug, Clone, Copy)]
pub struct ChainingRuns<'a> {
    pub table: &'a PinballConfig,
    pub rules: Rules,
    pub cfg: ChainingConfig,
    /// The agents given options: their settings (exploring and learning; they never discover
    /// options of their own).
    pub given_cfg: ChainingConfig,
    /// Episodes of skill chaining that produce the given options.
    pub prelearn: usize,
    pub given_options: GivenOptions,
    /// Trace the last episode of this chaining run into the sample.
    pub sample: Option<(usize, &'a Mutex<Option<Sample>>)>,
    /// Where to put the final tree of every chaining run.
    pub trees: Option<&'a Mutex<Vec<TreeRow>>>,
    /// Where to put where every given run's first episode spent its steps.
    pub first_steps: Option<&'a Mutex<Vec<FirstSteps>>>,
}

impl<'a> ChainingRuns<'a> {
    /// Runs `conditions` and `extra` (beside the first ones) through the harness. The given
    /// condition reuses what each chaining run ends with when that is what it would pre-learn
    /// anyway (same seed, same episodes), so it runs after the others.
    pub fn run(
        &self,
        conditions: &[Which],
        extra: Vec<Condition<'a>>,
        harness: &HarnessConfig,
    ) -> Result<ExperimentResult> {
        let (table, rules, cfg, given_cfg) = (self.table, self.rules, self.cfg, self.given_cfg);
        let want_given = conditions.contains(&Which::Given);
        let reuse = want_given
            && conditions.contains(&Which::Chaining)
            && self.prelearn == harness.episodes;
        let learned: Mutex<HashMap<usize, LearnedOptions>> = Mutex::new(HashMap::new());
        let mut first = Vec::new();
        for which in conditions {
            match which {
                Which::Flat => first.push(Condition::from_fn(
                    "flat",
                    move |ctx: RunContext, emit: &mut dyn FnMut(EpisodeRecord)| {
                        let mut env = table_env(table, rules, ctx.seed);
                        let mut learner = FlatLearner::new(env.spec(), cfg.task.flat(), ctx.seed)?;
                        for _ in 0..ctx.episodes {
                            emit(learner.episode(&mut env, None)?);
                        }
                        Ok::<(), skillbus_learn::FlatError>(())
                    },
                )),
                Which::Chaining => {
                    let (sample, learned, trees) = (self.sample, &learned, self.trees);
                    first.push(Condition::from_fn(
                        "chaining",
                        move |ctx: RunContext, emit: &mut dyn FnMut(EpisodeRecord)| {
                            let keep = sample.filter(|s| s.0 == ctx.run).map(|s| s.1);
                            let mut agent =
                                chain(table, rules, cfg, ctx.seed, ctx.episodes, emit, keep)?;
                            if let Some(rows) = trees {
                                let row = TreeRow::of(&mut agent, table, ctx.run)?;
                                if let Ok(mut rows) = rows.lock() {
                                    rows.push(row);
                                }
                            }
                            if reuse && let Ok(mut map) = learned.lock() {
                                map.insert(ctx.run, agent.into_options());
                            }
                            Ok::<(), ChainingError>(())
                        },
                    ));
                }
                Which::Given => {}
            }
        }
        first.extend(extra);
        let mut result = if first.is_empty() {
            ExperimentResult {
                base_seed: harness.base_seed,
                episodes: harness.episodes,
                conditions: Vec::new(),
            }
        } else {
            run_experiment(&first, harness)?
        };
        drop(first);
        if want_given {
            let (prelearn, which, first_steps) =
                (self.prelearn, self.given_options, self.first_steps);
            let learned = &learned;
            let given = Condition::from_fn(
                "given",
                move |ctx: RunContext, emit: &mut dyn FnMut(EpisodeRecord)| {
                    let stored = learned.lock().ok().and_then(|mut m| m.remove(&ctx.run));
                    let options = match stored {
                        Some(o) => o,
                        None => chain(table, rules, cfg, ctx.seed, prelearn, &mut |_| {}, None)?
                            .into_options(),
                    };
                    let options = match which {
                        GivenOptions::Converged => options.converged_only(),
                        GivenOptions::All => options,
                    };
                    let mut given = given_cfg;
                    given.tree.discover = false;
                    let seed = skillbus_chaining::given::given_seed(ctx.seed);
                    let mut env = table_env(table, rules, seed);
                    let mut agent = ChainingAgent::with_options(env.spec(), given, seed, options)?;
                    for e in 0..ctx.episodes {
                        let r = agent.episode(&mut env, None, false)?;
                        if e == 0
                            && let Some(rows) = first_steps
                            && let Ok(mut rows) = rows.lock()
                        {
                            rows.push(FirstSteps {
                                run: ctx.run,
                                ret: r.record.ret,
                                steps: r.record.steps,
                                split: r.split,
                            });
                        }
                        emit(r.record);
                    }
                    Ok::<(), ChainingError>(())
                },
            );
            let second = run_experiment(&[given], harness)?;
            result.conditions.extend(second.conditions);
        }
        Ok(result)
    }
}

/// One-sided Welch tests (a > b) over each run's mean return for every pair of conditions at
/// every window (0-based, end exclusive; windows past the last episode are skipped), written
/// to `tests.csv`; returns the file and one printable line per test. This experiment tests chaining and given against flat at the
/// windows the seed discusses (episodes 41–50 and the last ten).
pub fn write_tests(
    result: &ExperimentResult,
    pairs: &[(&str, &str)],
    windows: &[(usize, usize)],
    dir: &Path,
) -> Result<(PathBuf, Vec<String>)> {
    let path = dir.join("tests.csv");
    let mut lines = Vec::new();
    let windows: Vec<_> = windows
        .iter()
        .filter(|&&(_, hi)| hi <= result.episodes)
        .map(|&(lo, hi)| lo..hi)
        .collect();
    let mut out = CsvText::new(&TESTS_COLUMNS);
    for &(a, b) in pairs {
        let (Some(c), Some(base)) = (result.condition(a), result.condition(b)) else {
            continue;
        };
        for t in compare_windows(c, base, &windows) {
            lines.push(test_line(a, b, &t));
            out.row(test_row(a, b, &t));
        }
    }
    write_text(&path, &out.finish()?)?;
    Ok((path, lines))
}

/// The pinball-chaining experiment: its conditions on one table.
#[derive(Debug, Clone)]
pub struct PinballChaining {
    pub table: PinballConfig,
    pub rules: Rules,
    /// The chaining agents' settings (the flat condition uses their task learner).
    pub chaining: ChainingConfig,
    /// The given agents' settings.
    pub given: ChainingConfig,
    /// Episodes of skill chaining that produce the given options.
    pub prelearn: usize,
    pub given_options: GivenOptions,
    pub conditions: Vec<Which>,
    pub harness: HarnessConfig,
}

/// What a pinball-chaining run gives: the harness's results, the last episode of one chaining
/// run traced, every chaining run's final tree and where every given run's first episode
/// spent its steps.
#[derive(Debug)]
pub struct ChainingOutcome {
    pub result: ExperimentResult,
    pub sample: Option<Sample>,
    pub trees: Vec<TreeRow>,
    pub first_steps: Vec<FirstSteps>,
}

impl PinballChaining {
    /// Runs the conditions.
    ///
    /// # Errors
    /// No conditions, a bad configuration, or a failed run.
    pub fn run(&self) -> Result<ChainingOutcome> {
        if self.conditions.is_empty() {
            return Err(ExperimentError::Invalid("no conditions to run".into()));
        }
        let sample: Mutex<Option<Sample>> = Mutex::new(None);
        let trees: Mutex<Vec<TreeRow>> = Mutex::new(Vec::new());
        let first_steps: Mutex<Vec<FirstSteps>> = Mutex::new(Vec::new());
        let runs = ChainingRuns {
            table: &self.table,
            rules: self.rules,
            cfg: self.chaining,
            given_cfg: self.given,
            prelearn: self.prelearn,
            given_options: self.given_options,
            sample: Some((self.harness.only_run.unwrap_or(0), &sample)),
            trees: Some(&trees),
            first_steps: Some(&first_steps),
        };
        let result = runs.run(&self.conditions, Vec::new(), &self.harness)?;
        Ok(ChainingOutcome {
            result,
            sample: sample.into_inner().ok().flatten(),
            trees: trees.into_inner().unwrap_or_default(),
            first_steps: first_steps.into_inner().unwrap_or_default(),
        })
    }

    /// Writes what `outcome` has beyond the harness's CSVs into `dir`: `tests.csv` (chaining
    /// and given against flat at episodes 41–50 and the last ten), `first-episode.csv`,
    /// `trees.csv`, `given-first-steps.csv` and the sample run's figures; returns the files and
    /// the lines to print.
    ///
    /// # Errors
    /// A file that cannot be written or drawn.
    pub fn write_extras(
        &self,
        outcome: &mut ChainingOutcome,
        dir: &Path,
    ) -> Result<(Vec<PathBuf>, Vec<String>)> {
        let episodes = self.harness.episodes;
        let windows = [(40, 50), (episodes.saturating_sub(10), episodes)];
        let pairs = [("chaining", "flat"), ("given", "flat")];
        let (tests, mut lines) = write_tests(&outcome.result, &pairs, &windows, dir)?;
        let mut files = vec![tests];
        let cap = self.chaining.task.max_steps;
        files.extend(write_starts(&outcome.result, "flat", cap, dir, &mut lines)?);
        if !outcome.trees.is_empty() {
            files.push(write_trees(&mut outcome.trees, dir, &mut lines)?);
        }
        if !outcome.first_steps.is_empty() {
            files.push(write_first_steps(
                &mut outcome.first_steps,
                dir,
                &mut lines,
            )?);
        }
        if let Some(s) = &outcome.sample {
            files.extend(draw_sample(s, dir)?);
        }
        Ok((files, lines))
    }
}
