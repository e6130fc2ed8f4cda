//! `skillbus experiment pinball-chaining`: flat agents, skill-chaining agents and agents given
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
use std::time::Instant;

use anyhow::{Result, bail};
use clap::{Args, ValueEnum};
use skillbus_bus::Env;
use skillbus_chaining::{ChainingAgent, ChainingConfig, ChainingError, LearnedOptions};
use skillbus_experiments::{
    Condition, EpisodeRecord, ExperimentResult, RunContext, compare_windows, run_experiment,
};
use skillbus_learn::FlatLearner;
use skillbus_sim::pinball::{Pinball, PinballConfig, PinballOptions, Rules};

use super::super::chaining_args::{ChainingArgs, with_file};
use super::super::compare::{TESTS_HEADER, test_line, test_row, write_file};
use super::chaining_trees::{TreeRow, write_trees};
use super::given_steps::{FirstSteps, write_first_steps};
use super::starts::write_starts;
use super::{HarnessArgs, TableArgs, write_results};
use skillbus_experiments::studies::chaining_figures::{Sample, draw_sample};

/// Which of a chaining run's options the given condition gets.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum GivenOptions {
    /// Those whose initiation sets have converged: the skills the run announced.
    Converged,
    /// Every option, also those still gestating or learning their sets.
    All,
}

/// The experiment's conditions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Which {
    Flat,
    Chaining,
    Given,
}

#[derive(Debug, Args)]
pub struct PinballChainingArgs {
    #[command(flatten)]
    pub harness: HarnessArgs,
    #[command(flatten)]
    pub table: TableArgs,
    #[command(flatten)]
    pub chaining: ChainingArgs,
    /// Episodes of skill chaining that produce the given options.
    #[arg(long, default_value_t = 250)]
    pub prelearn: usize,
    /// Which of the pre-learned options the given agents get.
    #[arg(long, value_enum, default_value = "converged")]
    pub given_options: GivenOptions,
    /// Settings of the agents given options only, a TOML file in the `--chaining-config`
    /// format over the chaining agents' settings: e.g. `[option] end_outside = true` runs
    /// the same trees under another execution rule.
    #[arg(long, value_name = "FILE")]
    pub given_config: Option<PathBuf>,
    /// Conditions to run.
    #[arg(
        long,
        value_enum,
        value_delimiter = ',',
        default_value = "flat,chaining,given"
    )]
    pub conditions: Vec<Which>,
}

/// A fresh table for one run.
pub(super) fn table_env(table: &PinballConfig, rules: Rules, seed: u64) -> Pinball {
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
) -> Result<ChainingAgent, ChainingError> {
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

pub fn pinball_chaining(a: PinballChainingArgs) -> Result<()> {
    let (table, rules) = a.table.load()?;
    let cfg = a.chaining.config()?;
    let cap = cfg.task.max_steps;
    if a.conditions.is_empty() {
        bail!("no conditions to run");
    }
    let sample: Mutex<Option<Sample>> = Mutex::new(None);
    let trees: Mutex<Vec<TreeRow>> = Mutex::new(Vec::new());
    let first_steps: Mutex<Vec<FirstSteps>> = Mutex::new(Vec::new());
    let started = Instant::now();
    let given_cfg = match &a.given_config {
        Some(path) => with_file(cfg, path)?,
        None => cfg,
    };
    let runs = ChainingRuns {
        table: &table,
        rules,
        cfg,
        given_cfg,
        prelearn: a.prelearn,
        given_options: a.given_options,
        sample: Some((a.harness.run.unwrap_or(0), &sample)),
        trees: Some(&trees),
        first_steps: Some(&first_steps),
    };
    let result = runs.run(&a.conditions, Vec::new(), &a.harness)?;
    let elapsed = started.elapsed().as_secs_f64();
    let (dir, mut files) = write_results(&result, &a.harness, elapsed)?;
    let windows = [
        (40, 50),
        (a.harness.episodes.saturating_sub(10), a.harness.episodes),
    ];
    let pairs = [("chaining", "flat"), ("given", "flat")];
    files.push(write_tests(&result, &pairs, &windows, &dir)?);
    files.extend(write_starts(&result, "flat", cap, &dir)?);
    if let Ok(mut rows) = trees.into_inner()
        && !rows.is_empty()
    {
        files.push(write_trees(&mut rows, &dir)?);
    }
    if let Ok(mut rows) = first_steps.into_inner()
        && !rows.is_empty()
    {
        files.push(write_first_steps(&mut rows, &dir)?);
    }
    if let Some(s) = sample.into_inner().ok().flatten() {
        files.extend(draw_sample(&s, &dir)?);
    }
    println!("wall time {elapsed:.1} s");
    for p in files {
        println!("wrote {}", p.display());
    }
    Ok(())
}

/// The flat, chaining and given conditions on one table, for this experiment and others that
/// run them beside their own (`pinball-cst-agents`).
pub(super) struct ChainingRuns<'a> {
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
        harness: &HarnessArgs,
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
                base_seed: harness.seed,
                episodes: harness.episodes,
                conditions: Vec::new(),
            }
        } else {
            run_experiment(&first, &harness.config())?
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
            let second = run_experiment(&[given], &harness.config())?;
            result.conditions.extend(second.conditions);
        }
        Ok(result)
    }
}

/// One-sided Welch tests (a > b) over each run's mean return for every pair of conditions at
/// every window (0-based, end exclusive; windows past the last episode are skipped), printed
/// and written to `tests.csv`. This experiment tests chaining and given against flat at the
/// windows the seed discusses (episodes 41–50 and the last ten).
pub(super) fn write_tests(
    result: &ExperimentResult,
    pairs: &[(&str, &str)],
    windows: &[(usize, usize)],
    dir: &Path,
) -> Result<std::path::PathBuf> {
    let path = dir.join("tests.csv");
    let windows: Vec<_> = windows
        .iter()
        .filter(|&&(_, hi)| hi <= result.episodes)
        .map(|&(lo, hi)| lo..hi)
        .collect();
    let mut out = String::from(TESTS_HEADER);
    for &(a, b) in pairs {
        let (Some(c), Some(base)) = (result.condition(a), result.condition(b)) else {
            continue;
        };
        for t in compare_windows(c, base, &windows) {
            println!("{}", test_line(a, b, &t));
            out.push_str(&test_row(a, b, &t));
        }
    }
    write_file(&path, &out)?;
    Ok(path)
}
