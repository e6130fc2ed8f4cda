//! A subgoal option (seed §2.1.3, §3.2.1): its policy over its own abstraction, its initiation
//! set (a learned classifier), its termination condition (the target event T), the completion
//! reward c of R_o = R + c·T (eq. 3.2) and the maximum execution length s_max.

use crate::classifier::InitiationClassifier;
use crate::error::LearnError;

use super::policy::OptionPolicy;
use super::reward::option_reward;
use super::termination::Termination;

/// An option.
#[derive(Debug)]
pub struct SkillOption {
    name: String,
    policy: OptionPolicy,
    initiation: Box<dyn InitiationClassifier>,
    termination: Box<dyn Termination>,
    completion_reward: f64,
    max_steps: u32,
}

impl SkillOption {
    /// An option; an execution that has not triggered its target after `max_steps` primitive
    /// steps (s_max = 250 in the seed) has failed.
    ///
    /// # Errors
    /// A non-finite completion reward or `max_steps == 0`.
    pub fn new(
        name: impl Into<String>,
        policy: OptionPolicy,
        initiation: Box<dyn InitiationClassifier>,
        termination: Box<dyn Termination>,
        completion_reward: f64,
        max_steps: u32,
    ) -> Result<SkillOption, LearnError> {
        if !completion_reward.is_finite() {
            return Err(LearnError::NonFinite {
                what: "completion reward",
            });
        }
        if max_steps == 0 {
            return Err(LearnError::Parameter {
                name: "max_steps",
                value: 0.0,
                reason: "an option runs at least one step",
            });
        }
        Ok(SkillOption {
            name: name.into(),
            policy,
            initiation,
            termination,
            completion_reward,
            max_steps,
        })
    }

    pub fn name(&self) -> &str {
        &self.name
    }

    pub fn policy(&self) -> &OptionPolicy {
        &self.policy
    }

    pub fn policy_mut(&mut self) -> &mut OptionPolicy {
        &mut self.policy
    }

    pub fn initiation(&self) -> &dyn InitiationClassifier {
        self.initiation.as_ref()
    }

    /// The initiation classifier, to add examples to.
    pub fn initiation_mut(&mut self) -> &mut dyn InitiationClassifier {
        self.initiation.as_mut()
    }

    /// Replaces the initiation classifier.
    pub fn set_initiation(&mut self, initiation: Box<dyn InitiationClassifier>) {
        self.initiation = initiation;
    }

    pub fn termination(&self) -> &dyn Termination {
        self.termination.as_ref()
    }

    /// Replaces the termination condition (e.g. with a newer snapshot of a target region).
    pub fn set_termination(&mut self, termination: Box<dyn Termination>) {
        self.termination = termination;
    }

    /// c.
    pub fn completion_reward(&self) -> f64 {
        self.completion_reward
    }

    /// s_max.
    pub fn max_steps(&self) -> u32 {
        self.max_steps
    }

    /// I_o(state).
    ///
    /// # Errors
    /// A bad state.
    pub fn can_start(&mut self, state: &[f64]) -> Result<bool, LearnError> {
        self.initiation.predict(state)
    }

    /// T(s') for a step ending in `state`.
    ///
    /// # Errors
    /// A bad state.
    pub fn triggered(&self, state: &[f64], terminal: bool) -> Result<bool, LearnError> {
        self.termination.triggered(state, terminal)
    }

    /// R_o = R + c·T for a step with task reward `reward` (eq. 3.2).
    pub fn reward(&self, reward: f64, triggered: bool) -> f64 {
        option_reward(reward, self.completion_reward, triggered)
    }
}
