//! `skillbus experiment …`: the seed's experiments, run in process through the harness, written
//! as CSV and drawn as figures.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result};
use clap::{Args, Subcommand};
use skillbus_learn::FlatLearner;
use skillbus_learn::harness::{
    Condition, ConditionResult, EpisodeRecord, HarnessConfig, Progress, RunContext, run_experiment,
};
use skillbus_sim::pinball::{Pinball, PinballConfig, PinballOptions};

use super::agent::FlatLearnerArgs;
use super::sim::RulesArg;

#[derive(Debug, Subcommand)]
pub enum ExperimentCommand {
    /// The flat (no options) Sarsa learner on Pinball (seed §3.3.1's baseline).
    PinballFlat(PinballFlatArgs),
}

/// How many runs, episodes, and where results go: shared by every experiment.
#[derive(Debug, Args)]
pub struct HarnessArgs {
    /// Independent runs.
    #[arg(long, default_value_t = 10)]
    pub runs: usize,
    /// Episodes per run.
    #[arg(long, default_value_t = 100)]
    pub episodes: usize,
    /// Base seed every run's seed is derived from.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Reproduce only this run (results go to OUT/run-K).
    #[arg(long)]
    pub run: Option<usize>,
    /// Worker threads (default: one per core).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Output folder for the CSVs and figures.
    #[arg(long, default_value = "out/experiment")]
    pub out: PathBuf,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

impl HarnessArgs {
    fn config(&self) -> HarnessConfig {
        HarnessConfig::new(self.runs, self.episodes)
            .base_seed(self.seed)
            .only_run(self.run)
            .threads(self.threads)
            .progress(if self.quiet {
                Progress::Hidden
            } else {
                Progress::Auto
            })
    }

    fn out_dir(&self) -> PathBuf {
        match self.run {
            Some(k) => self.out.join(format!("run-{k}")),
            None => self.out.clone(),
        }
    }
}

#[derive(Debug, Args)]
pub struct PinballFlatArgs {
    #[command(flatten)]
    pub harness: HarnessArgs,
    /// Pinball configuration file, or a built-in name.
    #[arg(long, default_value = "simple")]
    pub config: String,
    #[arg(long, value_enum, default_value = "java")]
    pub rules: RulesArg,
    #[command(flatten)]
    pub learner: FlatLearnerArgs,
}

pub fn run(cmd: ExperimentCommand) -> Result<()> {
    match cmd {
        ExperimentCommand::PinballFlat(a) => pinball_flat(a),
    }
}

fn pinball_flat(a: PinballFlatArgs) -> Result<()> {
    let table = PinballConfig::resolve(&a.config)
        .with_context(|| format!("loading Pinball configuration {}", a.config))?;
    let flat = a.learner.config();
    let rules = a.rules.into();
    let condition = Condition::from_fn(
        "flat",
        |ctx: RunContext, emit: &mut dyn FnMut(EpisodeRecord)| {
            let mut env = Pinball::new(
                table.clone(),
                PinballOptions {
                    rules,
                    seed: ctx.seed,
                    max_steps: None,
                },
            );
            let mut learner = FlatLearner::new(skillbus_bus::Env::spec(&env), flat, ctx.seed)?;
            for _ in 0..ctx.episodes {
                emit(learner.episode(&mut env, None)?);
            }
            Ok::<(), skillbus_learn::FlatError>(())
        },
    );
    let started = Instant::now();
    let result = run_experiment(&[condition], &a.harness.config())?;
    let elapsed = started.elapsed().as_secs_f64();
    let dir = a.harness.out_dir();
    let written = result
        .write_csv(&dir)
        .with_context(|| format!("writing results to {}", dir.display()))?;
    let figures = skillbus_dashboards::report::render_summary(&written.summary)?;
    for c in &result.conditions {
        print_window_summary(c, a.harness.episodes);
    }
    let steps: u64 = result
        .conditions
        .iter()
        .flat_map(|c| &c.runs)
        .flat_map(|r| &r.episodes)
        .map(|e| e.steps)
        .sum();
    println!(
        "{steps} steps in {elapsed:.1} s: {:.0} steps/s (all threads, physics included)",
        steps as f64 / elapsed
    );
    for p in written
        .episodes
        .iter()
        .chain([&written.summary])
        .chain(&figures)
    {
        println!("wrote {}", p.display());
    }
    Ok(())
}

/// Mean return of the first and the last ten episodes, with 95 % confidence intervals.
fn print_window_summary(c: &ConditionResult, episodes: usize) {
    let w = 10.min(episodes);
    let first = c.window_stats(0..w);
    let last = c.window_stats(episodes - w..episodes);
    println!(
        "{}: mean return, episodes 1-{w}: {:.1} ± {:.1}; episodes {}-{episodes}: {:.1} ± {:.1} (95 % CI over {} runs)",
        c.name,
        first.mean,
        first.ci95,
        episodes - w + 1,
        last.mean,
        last.ci95,
        first.n
    );
}
