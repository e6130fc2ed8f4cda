//! The Playroom agents' parameters on the command line, shared by `agent playroom` and the
//! `experiment playroom*` commands (defaults: seed §4.2.2).

use clap::{Args, ValueEnum};
use skillbus_abstraction::DecisionRule;
use skillbus_learn::td::TraceKind;
use skillbus_playroom::{
    DEFAULT_PER_EPISODE, OptionActions, OptionKind, PlayroomConfig, TaskFeatures,
};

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

/// Which actions an option chooses from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum OptionActionsArg {
    /// All 13 (the seed's reading: τ = all for every Playroom abstraction).
    All,
    /// The four moves of the option's effector (a departure; the seed does not say).
    Effector,
}

/// Eligibility trace kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum TracesArg {
    Replacing,
    Accumulating,
}

/// How the task level encodes the inactive light/music settings.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum TaskFeaturesArg {
    /// The library's null abstraction: inactive settings' variables at −1 (every Fourier term 1).
    Gated,
    /// Inactive settings' features 0: one weight block per setting.
    Blocks,
}

/// How options learn (defaults: seed §4.2.2 and its reading; see `skillbus_playroom::config`).
#[derive(Debug, Clone, Args)]
pub struct OptionLearningArgs {
    /// Actions an option's policy chooses from.
    #[arg(long, value_enum, default_value = "all")]
    pub option_actions: OptionActionsArg,
    /// Trace kind of the option learners (the seed names none).
    #[arg(long, value_enum, default_value = "replacing")]
    pub option_traces: TracesArg,
    /// α of an option learning in a two-variable abstraction (seed: 0.0025).
    #[arg(long, default_value_t = 0.0025)]
    pub option_alpha: f64,
    /// α of an option learning without an abstraction (seed: 0.001).
    #[arg(long, default_value_t = 0.001)]
    pub option_alpha_none: f64,
    /// λ of the option learners (seed: 0.9).
    #[arg(long, default_value_t = 0.9)]
    pub option_lambda: f64,
}

impl OptionLearningArgs {
    /// Applies the flags to `c`.
    pub fn apply(&self, c: &mut PlayroomConfig) {
        c.option.actions = match self.option_actions {
            OptionActionsArg::All => OptionActions::All,
            OptionActionsArg::Effector => OptionActions::Effector,
        };
        c.option.sarsa.traces = match self.option_traces {
            TracesArg::Replacing => TraceKind::Replacing,
            TracesArg::Accumulating => TraceKind::Accumulating,
        };
        c.option.sarsa.alpha = self.option_alpha;
        c.option.alpha_none = self.option_alpha_none;
        c.option.sarsa.lambda = self.option_lambda;
    }
}

/// Playroom agent parameters.
#[derive(Debug, Clone, Args)]
pub struct PlayroomArgs {
    #[command(flatten)]
    pub learning: OptionLearningArgs,
    /// Task-level encoding of the inactive light/music settings (the seed is silent).
    #[arg(long, value_enum, default_value = "blocks")]
    pub task_features: TaskFeaturesArg,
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
    /// Sample trajectories an option sends to its selection per task episode, the first
    /// ones (0: every one, the seed's literal reading). The seed is silent; every trajectory
    /// of an episode shares its layout, see `SelectionSettings::per_episode`.
    #[arg(long, default_value_t = DEFAULT_PER_EPISODE)]
    pub select_per_episode: u64,
    /// On a switch back to an abstraction learned in before, resume the policy learned there
    /// instead of starting a new one from the selection's fit (the seed is silent).
    #[arg(long)]
    pub switch_resume: bool,
}

impl PlayroomArgs {
    pub fn config(&self) -> PlayroomConfig {
        let mut c = PlayroomConfig {
            max_steps: self.max_steps,
            ..PlayroomConfig::default()
        };
        c.option.max_steps = self.option_max_steps;
        self.learning.apply(&mut c);
        c.task_features = match self.task_features {
            TaskFeaturesArg::Gated => TaskFeatures::Gated,
            TaskFeaturesArg::Blocks => TaskFeatures::Blocks,
        };
        c.selection.after_episodes = self.select_after;
        c.selection.per_episode = (self.select_per_episode > 0).then_some(self.select_per_episode);
        c.selection.resume = self.switch_resume;
        c.selection.rule = DecisionRule {
            min_episodes: self.select_min_trajectories,
            commit_confidence: self.commit_confidence,
            switch_confidence: self.switch_confidence,
        };
        c
    }
}
