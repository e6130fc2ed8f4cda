//! An option's policy while it executes: Sarsa(λ) over the option's current abstraction with
//! the option reward −1 per step (target reached = terminal, value 0), or the step-optimal
//! policy of [`skillbus_sim::playroom::toward`] (the "given optimal option policies" of seed
//! Fig. 4.9), which does not learn.
//!
//! Options learn on-policy, from their own executions only (seed §4.2.2: Sarsa(λ) with
//! λ = 0.9), which is why this is not [`skillbus_learn::options::OptionPolicy`] (one-step
//! off-policy Q-learning from every transition, the skill-chaining learner of Table 3.1).
//! Every Playroom abstraction keeps all 13 actions (τ = all); the option may choose from fewer
//! ([`crate::config::OptionActions`]), which replaces τ, and its local actions are then mapped
//! back to primitives.

use skillbus_abstraction::InitialValue;
use skillbus_learn::{AbstractionMap, Agent, FourierBasis};
use skillbus_sim::playroom::{NUM_ACTIONS, OptionTarget, Room, STATE_DIM};
use skillbus_wire::msg::Abstraction;

use crate::error::PlayroomError;

/// The option reward of every step (seed: −1 per step until the target is reached).
pub const OPTION_STEP_REWARD: f64 = -1.0;

/// What an option acts with.
#[derive(Debug, Clone)]
pub enum SkillPolicy {
    /// Sarsa(λ) over an abstraction.
    Learned {
        /// Name of the abstraction.
        abstraction: String,
        agent: Box<Agent<FourierBasis>>,
        /// Primitive action of each local action.
        actions: Vec<u32>,
    },
    /// The shortest-path policy toward the target.
    Optimal(OptionTarget),
}

impl SkillPolicy {
    /// A learner over `abstraction`'s features choosing among the primitive `actions` (they
    /// replace the abstraction's τ), with zero weights, or with Q(s, a) = V(s) of `initial`
    /// (upgraded to the abstraction's own basis, seed §4.1.2) when given.
    ///
    /// # Errors
    /// An abstraction that does not fit the Playroom, no or unknown actions, or an initial
    /// value over other inputs or a basis that cannot be upgraded.
    pub fn learned(
        abstraction: &Abstraction,
        actions: &[u32],
        td: skillbus_learn::TdConfig,
        initial: Option<&InitialValue>,
        seed: u64,
    ) -> Result<SkillPolicy, PlayroomError> {
        let restricted = Abstraction {
            actions: Some(actions.to_vec()),
            ..abstraction.clone()
        };
        let map = AbstractionMap::new(&restricted, STATE_DIM, NUM_ACTIONS)?;
        let actions = map.actions().to_vec();
        let mut agent = Agent::with_abstraction(map, td, seed)?;
        if let Some(v) = initial {
            if v.abstraction != abstraction.name {
                return Err(PlayroomError::NotPlayroom(format!(
                    "initial value of {:?} given for abstraction {:?}",
                    v.abstraction, abstraction.name
                )));
            }
            let q = v.upgrade(abstraction.fourier)?.to_policy(actions.len());
            agent.load_policy(&q)?;
        }
        Ok(SkillPolicy::Learned {
            abstraction: abstraction.name.clone(),
            agent: Box::new(agent),
            actions,
        })
    }

    /// Name of the abstraction learned in (`optimal` for the given optimal policy).
    pub fn abstraction(&self) -> &str {
        match self {
            SkillPolicy::Learned { abstraction, .. } => abstraction,
            SkillPolicy::Optimal(_) => "optimal",
        }
    }

    /// The learner, if this policy learns.
    pub fn agent(&self) -> Option<&Agent<FourierBasis>> {
        match self {
            SkillPolicy::Learned { agent, .. } => Some(agent),
            SkillPolicy::Optimal(_) => None,
        }
    }

    /// Starts an execution in `state`; returns the first primitive action.
    ///
    /// # Errors
    /// A bad state.
    pub fn begin(&mut self, state: &[f64]) -> Result<u32, PlayroomError> {
        match self {
            SkillPolicy::Learned { agent, actions, .. } => {
                let local = agent.begin(state)?;
                Ok(primitive(actions, local))
            }
            SkillPolicy::Optimal(target) => optimal(*target, state),
        }
    }

    /// The last action led to `next_state`: learns from the step (−1; terminal when the
    /// target is `reached`) and returns the next action, `None` when reached.
    ///
    /// # Errors
    /// A bad state, or no execution running.
    pub fn step(
        &mut self,
        next_state: &[f64],
        reached: bool,
    ) -> Result<Option<u32>, PlayroomError> {
        match self {
            SkillPolicy::Learned { agent, actions, .. } => {
                let next = agent.step(OPTION_STEP_REWARD, next_state, reached)?;
                Ok(next.map(|a| primitive(actions, a)))
            }
            SkillPolicy::Optimal(target) => {
                if reached {
                    Ok(None)
                } else {
                    optimal(*target, next_state).map(Some)
                }
            }
        }
    }

    /// The execution is stopped in `next_state` before reaching the target (step cap, or the
    /// task episode ended or was cut): the last step is learned bootstrapping from there, and
    /// the execution is abandoned.
    ///
    /// # Errors
    /// A bad state, or no execution running.
    pub fn cut(&mut self, next_state: &[f64]) -> Result<(), PlayroomError> {
        if let SkillPolicy::Learned { agent, .. } = self {
            agent.step(OPTION_STEP_REWARD, next_state, false)?;
            agent.control_mut().end_episode();
        }
        Ok(())
    }
}

/// The primitive of local action `local` (the learner only returns local actions it has).
fn primitive(actions: &[u32], local: usize) -> u32 {
    actions
        .get(local)
        .copied()
        .unwrap_or(skillbus_sim::playroom::rules::INTERACT)
}

fn optimal(target: OptionTarget, state: &[f64]) -> Result<u32, PlayroomError> {
    let room = Room::from_state(state).ok_or_else(|| {
        PlayroomError::NotPlayroom(format!("a state of {} variables", state.len()))
    })?;
    // Already over the object: any action will do; the caller never starts it there.
    Ok(target
        .toward(&room)
        .map_or(skillbus_sim::playroom::rules::INTERACT, |a| a.index()))
}
