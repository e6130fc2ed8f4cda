//! The Playroom agents' parameters on the command line, shared by `agent playroom` and the
//! `experiment playroom*` commands (defaults: seed §4.2.2).

use clap::{Args, ValueEnum};
use skillbus_abstraction::DecisionRule;
use skillbus_playroom::{OptionKind, PlayroomConfig};

/// How options learn (seed Fig. 4.9).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum OptionsArg {
    /// No abstraction: the 30 differences.
    None,
    /// The correct pair abstraction given.
    Given,
    /// Abstraction selection.
    #[value(alias = "selection")]
    Select,
    /// The 15 options given from the start with the step-optimal policy.
    Optimal,
}

impl From<OptionsArg> for OptionKind {
    fn from(o: OptionsArg) -> OptionKind {
        match o {
            OptionsArg::None => OptionKind::None,
            OptionsArg::Given => OptionKind::Given,
            OptionsArg::Select => OptionKind::Selection,
            OptionsArg::Optimal => OptionKind::Optimal,
        }
    }
}

/// Playroom agent parameters (the learning rates are the seed's and not exposed).
#[derive(Debug, Clone, Args)]
pub struct PlayroomArgs {
    /// Task episode step cap (the seed names none; its episodes run to ~10⁵ steps and more).
    #[arg(long, default_value_t = 1_000_000)]
    pub max_steps: u64,
    /// Step cap of one option execution (the seed names none).
    #[arg(long, default_value_t = 1000)]
    pub option_max_steps: u32,
    /// Task episodes before the selection commitment rule is consulted (seed: 5).
    #[arg(long, default_value_t = 5)]
    pub select_after: u64,
    /// Finished sample trajectories an option needs before it may commit (seed: 5).
    #[arg(long, default_value_t = 5)]
    pub select_min_trajectories: u64,
    /// Posterior the best abstraction needs for the first commitment (seed: 0.95).
    #[arg(long, default_value_t = 0.95)]
    pub commit_confidence: f64,
    /// Posterior another abstraction needs to replace the committed one (seed: 0.95).
    #[arg(long, default_value_t = 0.95)]
    pub switch_confidence: f64,
}

impl PlayroomArgs {
    pub fn config(&self) -> PlayroomConfig {
        let mut c = PlayroomConfig {
            max_steps: self.max_steps,
            ..PlayroomConfig::default()
        };
        c.option.max_steps = self.option_max_steps;
        c.selection.after_episodes = self.select_after;
        c.selection.rule = DecisionRule {
            min_episodes: self.select_min_trajectories,
            commit_confidence: self.commit_confidence,
            switch_confidence: self.switch_confidence,
        };
        c
    }
}
