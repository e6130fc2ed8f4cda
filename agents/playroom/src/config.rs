//! Parameters of the Playroom agents, with seed §4.2.2's values as defaults.

use skillbus_abstraction::{DecisionRule, SelectorConfig};
use skillbus_learn::TdConfig;
use skillbus_learn::td::TraceKind;

use skillbus_sim::playroom::{NUM_ACTIONS, OptionTarget};

use crate::error::PlayroomError;
use crate::task_basis::TaskFeatures;

/// Sarsa(λ) parameters of one learner.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sarsa {
    pub alpha: f64,
    pub gamma: f64,
    pub lambda: f64,
    pub epsilon: f64,
    /// The seed names no trace kind. skillbus's replacing traces set e_i = α_i φ_i for every
    /// non-zero feature of the action taken, and a Fourier feature is non-zero almost
    /// everywhere: an action taken again has its trace replaced by the latest φ, so a run of
    /// the same action (the usual way across a room) keeps no trace of its earlier states.
    pub traces: TraceKind,
}

impl Sarsa {
    /// As a [`TdConfig`].
    pub fn td(&self) -> TdConfig {
        TdConfig::sarsa(self.alpha, self.gamma, self.lambda, self.epsilon).with_traces(self.traces)
    }

    /// The same with another α.
    pub fn with_alpha(self, alpha: f64) -> Sarsa {
        Sarsa { alpha, ..self }
    }
}

/// Which primitive actions an option's policy chooses from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum OptionActions {
    /// All 13 (the library's τ is "all" for every Playroom abstraction, and the seed's random
    /// sample policy draws "from the 13 available actions").
    #[default]
    All,
    /// Only the four moves of the option's own effector: the other effectors' moves and
    /// interact never bring that effector closer, and each is a −1 self-loop in a pair
    /// abstraction. The seed does not say; this is a departure behind a flag.
    Effector,
}

impl OptionActions {
    /// The primitive actions of an option for `target`, ascending.
    pub fn of(self, target: OptionTarget) -> Vec<u32> {
        match self {
            OptionActions::All => (0..NUM_ACTIONS as u32).collect(),
            OptionActions::Effector => {
                let e = 4 * target.effector.index() as u32;
                (e..e + 4).collect()
            }
        }
    }
}

/// How options learn: one step size per representation, the rest shared (seed §4.2.2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OptionLearning {
    /// γ, λ, ε of every option (seed: 1, 0.9, 0.01) and α of an option learning in a two-variable
    /// abstraction with the full 10th-order basis (seed: 0.0025).
    pub sarsa: Sarsa,
    /// α without an abstraction: the 30 differences, 10th-order independent basis (seed: 0.001).
    pub alpha_none: f64,
    /// The actions an option's policy chooses from.
    pub actions: OptionActions,
    /// α of an option that committed to the null abstraction (120 task features, 10th-order
    /// independent, 1320 terms). The seed names none; the task level's 0.00005 is used, the
    /// rate chosen for that same representation.
    pub alpha_null: f64,
    /// An execution that has not reached its target after this many primitive steps is cut
    /// (the seed names no cap).
    pub max_steps: u32,
}

/// Default of [`SelectionSettings::per_episode`].
pub const DEFAULT_PER_EPISODE: u64 = 20;

/// Abstraction selection inside the agent (seed §4.2.2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SelectionSettings {
    /// The selector's γ, ρ, η and selection order (seed: 1, 0.95, 1e-4, 2nd order).
    pub selector: SelectorConfig,
    /// Commit after k sample trajectories at ≥ 95 %, switch later only at ≥ 95 %.
    pub rule: DecisionRule,
    /// The commitment rule is not consulted before this many task episodes have finished
    /// (seed: "at least 5 episodes", the dashed line of Fig. 4.9); trajectories are still
    /// collected before.
    pub after_episodes: u64,
    /// Only executions that reached the target are sample trajectories. The returns of an
    /// execution cut by the step cap measure the time left to the cap, not the distance to
    /// the target; with them in, the null abstraction (whose light/music gates change with
    /// time when an execution toggles a switch) won with confidence 1.0 for every option.
    pub reached_only: bool,
    /// At most this many sample trajectories per option and task episode go to the option's
    /// session (the first ones that qualify; `None`: every one). The seed is silent. Every
    /// execution of one episode runs in the same random layout, and it is new layouts that
    /// tell the correct pair from the pairs sharing its effector or object (seed Fig. 4.4);
    /// hundreds of near-target trajectories from one layout counted as independent samples
    /// make the BIC posterior over-confident, and its Kish sample count n then grows by
    /// thousands per episode once the option has learned. The pair abstractions fit the
    /// option's value function less well than the 241-term null abstraction (ln e higher by
    /// 0.2–0.36 on the agents' trajectories), so the null's likelihood gain, ∝ n, overtakes
    /// its penalty, ∝ ln n, near n ≈ 10⁴: with every trajectory counted the agents switched
    /// to `null` and back about once per 100 trajectories from episode 6 on
    /// (docs/results/playroom-kish/). With a cap, evidence grows with the layouts seen
    /// (docs/results/playroom-per-episode/).
    pub per_episode: Option<u64>,
    /// A switch back to a library abstraction the option learned in before resumes the
    /// policy it learned there, instead of a new one from the selection's fit (the seed is
    /// silent; it describes a switch as starting from the fit). Off by default: in 10 Fig. 4.9
    /// runs the two runs with switches back did worse with it (docs/results/playroom-per-episode/).
    pub resume: bool,
}

impl Default for SelectionSettings {
    fn default() -> Self {
        SelectionSettings {
            selector: SelectorConfig {
                selection_order: Some(2),
                ..SelectorConfig::default()
            },
            rule: DecisionRule::default(),
            after_episodes: 5,
            reached_only: true,
            per_episode: Some(DEFAULT_PER_EPISODE),
            resume: false,
        }
    }
}

/// Everything the Playroom agent needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlayroomConfig {
    /// The task level: Sarsa(λ) over the 120 task features, 10th-order independent basis
    /// (seed: α = 0.00005, γ = 1, λ = 0.9, ε = 0.01).
    pub task: Sarsa,
    /// How the task level encodes the inactive light/music settings (seed: silent).
    pub task_features: TaskFeatures,
    pub option: OptionLearning,
    pub selection: SelectionSettings,
    /// Task Q of a new option's action everywhere (the value every action starts with).
    pub option_initial_value: f64,
    /// Task episode step cap (the episode is cut, not terminal).
    pub max_steps: u64,
}

impl Default for PlayroomConfig {
    fn default() -> Self {
        PlayroomConfig {
            task: Sarsa {
                alpha: 0.00005,
                gamma: 1.0,
                lambda: 0.9,
                epsilon: 0.01,
                traces: TraceKind::Replacing,
            },
            task_features: TaskFeatures::Blocks,
            option: OptionLearning {
                sarsa: Sarsa {
                    alpha: 0.0025,
                    gamma: 1.0,
                    lambda: 0.9,
                    epsilon: 0.01,
                    traces: TraceKind::Replacing,
                },
                actions: OptionActions::All,
                alpha_none: 0.001,
                alpha_null: 0.00005,
                max_steps: 1000,
            },
            selection: SelectionSettings::default(),
            option_initial_value: 0.0,
            max_steps: 1_000_000,
        }
    }
}

impl PlayroomConfig {
    /// Checks what the learners do not check themselves.
    ///
    /// # Errors
    /// [`PlayroomError::Parameter`] for a zero step cap.
    pub fn validate(&self) -> Result<(), PlayroomError> {
        if self.option.max_steps == 0 {
            return Err(PlayroomError::Parameter {
                name: "option.max_steps",
                value: 0.0,
                reason: "an option runs at least one step",
            });
        }
        if self.max_steps == 0 {
            return Err(PlayroomError::Parameter {
                name: "max_steps",
                value: 0.0,
                reason: "an episode runs at least one step",
            });
        }
        if self.selection.per_episode == Some(0) {
            return Err(PlayroomError::Parameter {
                name: "selection.per_episode",
                value: 0.0,
                reason: "a cap of 0 trajectories would never select (use None for no cap)",
            });
        }
        if !self.option_initial_value.is_finite() {
            return Err(PlayroomError::Parameter {
                name: "option_initial_value",
                value: self.option_initial_value,
                reason: "must be finite",
            });
        }
        self.selection.rule.validate()?;
        self.selection.selector.validate()?;
        for sarsa in [self.task, self.option.sarsa] {
            sarsa.td().validate()?;
        }
        for alpha in [self.option.alpha_none, self.option.alpha_null] {
            self.option.sarsa.with_alpha(alpha).td().validate()?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_the_seeds_and_are_checked() {
        let c = PlayroomConfig::default();
        assert_eq!(
            (c.task.alpha, c.task.lambda, c.task.epsilon),
            (0.00005, 0.9, 0.01)
        );
        assert_eq!(c.option.sarsa.alpha, 0.0025);
        assert_eq!(c.option.alpha_none, 0.001);
        assert_eq!(c.option.actions, OptionActions::All);
        assert_eq!(c.task_features, TaskFeatures::Blocks);
        assert_eq!(c.selection.selector.selection_order, Some(2));
        assert_eq!(c.selection.rule.min_episodes, 5);
        assert_eq!(c.selection.per_episode, Some(DEFAULT_PER_EPISODE));
        assert!(c.validate().is_ok());
        let mut bad = c;
        bad.option.max_steps = 0;
        assert!(bad.validate().is_err());
        let mut bad = c;
        bad.option.alpha_none = -1.0;
        assert!(bad.validate().is_err());
    }
}
