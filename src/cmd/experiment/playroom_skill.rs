//! `skillbus experiment playroom-skill`: the flags of one Playroom option learned on its own
//! (seed Fig. 4.8); the study is `skillbus_experiments::studies::playroom_skill`.

use anyhow::Result;
use clap::{Args, ValueEnum};
use skillbus_experiments::studies::playroom_skill::{
    PlayroomSkillStudy, Which, playroom_skill as run,
};
use skillbus_playroom::PlayroomConfig;

use super::super::playroom_args::OptionLearningArgs;
use super::{HarnessArgs, report};

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum WhichArg {
    None,
    Given,
    SelectionOptimal,
    SelectionRandom,
}

impl From<WhichArg> for Which {
    fn from(w: WhichArg) -> Which {
        match w {
            WhichArg::None => Which::None,
            WhichArg::Given => Which::Given,
            WhichArg::SelectionOptimal => Which::SelectionOptimal,
            WhichArg::SelectionRandom => Which::SelectionRandom,
        }
    }
}

#[derive(Debug, Args)]
pub struct PlayroomSkillArgs {
    #[command(flatten)]
    pub harness: HarnessArgs,
    #[command(flatten)]
    pub learning: OptionLearningArgs,
    /// The option target, `effector-object` (e.g. `hand-ball`).
    #[arg(long, default_value = "hand-ball")]
    pub target: String,
    /// Step cap per episode.
    #[arg(long, default_value_t = 10_000)]
    pub max_steps: u64,
    /// Sample trajectories for selection.
    #[arg(long, default_value_t = 20)]
    pub samples: usize,
    /// Step cap of a sample trajectory (those that do not reach the target are drawn again).
    #[arg(long, default_value_t = 5000)]
    pub sample_max_steps: usize,
    /// Conditions to run.
    #[arg(
        long,
        value_enum,
        value_delimiter = ',',
        default_value = "none,given,selection-optimal,selection-random"
    )]
    pub conditions: Vec<WhichArg>,
}

pub fn playroom_skill(a: PlayroomSkillArgs) -> Result<()> {
    let mut playroom = PlayroomConfig::default();
    a.learning.apply(&mut playroom);
    let study = PlayroomSkillStudy {
        playroom,
        target: a.target.clone(),
        max_steps: a.max_steps,
        samples: a.samples,
        sample_max_steps: a.sample_max_steps,
        conditions: a.conditions.iter().map(|&w| w.into()).collect(),
        harness: a.harness.config(),
    };
    let (files, lines) = run(&study, &a.harness.out_dir())?;
    report(&lines, &files);
    Ok(())
}
