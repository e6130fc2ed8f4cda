//! `skillbus experiment pinball-flat`: the flags of the flat Sarsa learner on Pinball (seed
//! §3.3.1's baseline); the study is `skillbus_experiments::studies::pinball_flat`.

use std::time::Instant;

use anyhow::Result;
use clap::Args;
use skillbus_experiments::studies::pinball_flat::PinballFlat;

use super::super::agent::FlatLearnerArgs;
use super::{HarnessArgs, TableArgs, report, write_results};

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
    let study = PinballFlat {
        table,
        rules,
        learner: a.learner.config(),
        harness: a.harness.config(),
    };
    let started = Instant::now();
    let result = study.run()?;
    let (_, files) = write_results(&result, &a.harness, started.elapsed().as_secs_f64())?;
    report(&[], &files);
    Ok(())
}
