//! One option learned on its own (seed Fig. 4.8): each episode a fresh random layout in which
//! the target is not yet reached, run until the effector is over the object (or a step cap);
//! the measure is steps per episode.
//!
//! The learner starts with no abstraction (the 30 differences), with the correct pair
//! abstraction, or with the abstraction chosen by selection from sample trajectories of the
//! target (optimal or random policy, [`skillbus_sim::playroom::option_trajectory`]) and the
//! selection's fitted value function as its initial Q.

use rand::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use skillbus_abstraction::{Selection, Selector};
use skillbus_learn::run::EpisodeRecord;
use skillbus_sim::playroom::features::{
    abstraction_library, differences_abstraction, pair_abstraction,
};
use skillbus_sim::playroom::rules::apply;
use skillbus_sim::playroom::sample::start_room;
use skillbus_sim::playroom::{
    NUM_ACTIONS, OptionTarget, PlayAction, STATE_DIM, SamplePolicy, option_trajectory,
};

use crate::config::PlayroomConfig;
use crate::error::PlayroomError;
use crate::policy::SkillPolicy;
use crate::skill::option_alpha;

/// How the single skill starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SkillStart {
    /// No abstraction (seed §4.2.2): the 30 differences, α = 0.001.
    None,
    /// The correct pair abstraction, zero weights.
    Given,
    /// Selection from `samples` trajectories of `policy` that reach the target within
    /// `max_steps` steps (others are drawn again); the chosen abstraction with the fitted V
    /// as initial Q.
    Selected {
        policy: SamplePolicy,
        samples: usize,
        max_steps: usize,
    },
}

/// A single option learned over episodes.
#[derive(Debug)]
pub struct SkillLearner {
    target: OptionTarget,
    policy: SkillPolicy,
    rng: ChaCha8Rng,
    max_steps: u64,
    selection: Option<Selection>,
}

impl SkillLearner {
    /// A learner for `target` started as `start`, with `cfg.option`'s parameters; episodes are
    /// cut after `max_steps` steps.
    ///
    /// # Errors
    /// Bad parameters, or a selection that fails.
    pub fn new(
        target: OptionTarget,
        start: SkillStart,
        cfg: &PlayroomConfig,
        max_steps: u64,
        seed: u64,
    ) -> Result<SkillLearner, PlayroomError> {
        cfg.validate()?;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let policy_seed = rng.next_u64();
        let mut selection = None;
        let (abstraction, initial) = match start {
            SkillStart::None => (differences_abstraction(), None),
            SkillStart::Given => (pair_abstraction(target), None),
            SkillStart::Selected {
                policy,
                samples,
                max_steps,
            } => {
                let library = abstraction_library();
                let sel_cfg = skillbus_abstraction::SelectorConfig {
                    seed: rng.next_u64(),
                    ..cfg.selection.selector
                };
                let mut selector = Selector::new(&library, STATE_DIM, NUM_ACTIONS, sel_cfg)?;
                // Only trajectories that reach the target, as the agent's options use (see
                // `SelectionSettings::reached_only`); at most 100 draws per sample.
                let (mut kept, mut drawn) = (0, 0);
                while kept < samples.max(1) && drawn < 100 * samples.max(1) {
                    let t = option_trajectory(&mut rng, target, policy, max_steps);
                    drawn += 1;
                    if t.terminal {
                        selector.observe_trajectory(&t)?;
                        kept += 1;
                    }
                }
                let s = selector.select()?;
                let abstraction = library[s.chosen].clone();
                let initial = s.initial.clone();
                selection = Some(s);
                (abstraction, Some(initial))
            }
        };
        let td = cfg
            .option
            .sarsa
            .with_alpha(option_alpha(&abstraction, cfg))
            .td();
        let policy = SkillPolicy::learned(
            &abstraction,
            &cfg.option.actions.of(target),
            td,
            initial.as_ref(),
            policy_seed,
        )?;
        Ok(SkillLearner {
            target,
            policy,
            rng,
            max_steps: max_steps.max(1),
            selection,
        })
    }

    /// The selection the learner started from, if any.
    pub fn selection(&self) -> Option<&Selection> {
        self.selection.as_ref()
    }

    /// Name of the abstraction learned in.
    pub fn abstraction(&self) -> &str {
        self.policy.abstraction()
    }

    pub fn policy(&self) -> &SkillPolicy {
        &self.policy
    }

    /// One episode from a fresh layout; the record's return is −steps.
    ///
    /// # Errors
    /// A learning update failed.
    pub fn episode(&mut self) -> Result<EpisodeRecord, PlayroomError> {
        let mut room = start_room(&mut self.rng, self.target);
        let mut action = self.policy.begin(&room.to_state())?;
        let mut steps = 0u64;
        loop {
            let a = PlayAction::from_index(action).unwrap_or(PlayAction::Interact);
            apply(&mut room, a);
            steps += 1;
            let state = room.to_state();
            let reached = self.target.reached(&state);
            if !reached && steps >= self.max_steps {
                self.policy.cut(&state)?;
                break;
            }
            match self.policy.step(&state, reached)? {
                Some(next) => action = next,
                None => break,
            }
        }
        Ok(EpisodeRecord::new(-(steps as f64), steps))
    }
}
