//! `skillbus experiment pinball-flat`: the flat Sarsa learner on Pinball (seed §3.3.1's
//! baseline).

use std::time::Instant;

use anyhow::{Context, Result};
use clap::Args;
use skillbus_learn::FlatLearner;
use skillbus_learn::harness::{Condition, EpisodeRecord, RunContext, run_experiment};
use skillbus_sim::pinball::{Pinball, PinballConfig, PinballOptions};

use super::super::agent::FlatLearnerArgs;
use super::super::sim::RulesArg;
use super::{HarnessArgs, write_results};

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

pub fn pinball_flat(a: PinballFlatArgs) -> Result<()> {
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
    let (_, files) = write_results(&result, &a.harness, started.elapsed().as_secs_f64())?;
    for p in files {
        println!("wrote {}", p.display());
    }
    Ok(())
}
