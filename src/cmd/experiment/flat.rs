//! `skillbus experiment pinball-flat`: the flat Sarsa learner on Pinball (seed §3.3.1's
//! baseline).

use std::time::Instant;

use anyhow::Result;
use clap::Args;
use skillbus_experiments::{Condition, EpisodeRecord, RunContext, run_experiment};
use skillbus_learn::FlatLearner;
use skillbus_sim::pinball::{Pinball, PinballOptions};

use super::super::agent::FlatLearnerArgs;
use super::{HarnessArgs, TableArgs, write_results};

#[derive(Debug, Args)]
pub struct PinballFlatArgs {
    #[command(flatten)]
    pub harness: HarnessArgs,
    #[command(flatten)]
    pub table: TableArgs,
    #[command(flatten)]
    pub learner: FlatLearnerArgs,
}

pub fn pinball_flat(a: PinballFlatArgs) -> Result<()> {
    let (table, rules) = a.table.load()?;
    let flat = a.learner.config();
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
