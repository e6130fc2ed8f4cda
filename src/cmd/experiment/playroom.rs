//! `skillbus experiment playroom`: the flags of the Playroom agents' learning curves (seed
//! Fig. 4.9); the study is `skillbus_experiments::studies::playroom`.

use anyhow::Result;
use clap::Args;
use skillbus_experiments::studies::playroom::{PlayroomStudy, playroom as run};
use skillbus_playroom::OptionKind;

use super::super::playroom_args::{OptionsArg, PlayroomArgs};
use super::{HarnessArgs, report};

#[derive(Debug, Args)]
pub struct PlayroomExperimentArgs {
    #[command(flatten)]
    pub harness: HarnessArgs,
    #[command(flatten)]
    pub playroom: PlayroomArgs,
    /// Conditions to run.
    #[arg(
        long,
        value_enum,
        value_delimiter = ',',
        default_value = "optimal,given,none,select"
    )]
    pub conditions: Vec<OptionsArg>,
}

pub fn playroom(a: PlayroomExperimentArgs) -> Result<()> {
    let study = PlayroomStudy {
        playroom: a.playroom.config(),
        select_after: a.playroom.select_after,
        kinds: a.conditions.iter().map(|&w| OptionKind::from(w)).collect(),
        harness: a.harness.config(),
    };
    let (files, lines) = run(&study, &a.harness.out_dir())?;
    report(&lines, &files);
    Ok(())
}
