//! Sample trajectories of one option target (seed §4.3, Fig. 4.5–4.8): from a random layout,
//! follow the step-optimal policy or uniformly random actions until the effector is over the
//! object, with the option's reward of −1 per step.
//!
//! The start layout is redrawn while the target is already reached, so every trajectory has at
//! least one step. The random policy draws from all 13 actions (so it also interacts, and may
//! switch the light or the music); its trajectories are cut at `max_steps` and then end
//! non-terminal.

use rand::Rng;
use skillbus_wire::msg::{Action, Trajectory};

use super::layout::random_room;
use super::rules::{NUM_ACTIONS, PlayAction, STEP_REWARD, apply};
use super::state::Room;
use super::targets::OptionTarget;

/// How the sample trajectories act.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SamplePolicy {
    /// The step-optimal policy of [`OptionTarget::toward`].
    Optimal,
    /// A uniformly random action among the 13 at every step.
    Random,
}

impl SamplePolicy {
    /// `optimal` or `random`.
    pub fn name(self) -> &'static str {
        match self {
            SamplePolicy::Optimal => "optimal",
            SamplePolicy::Random => "random",
        }
    }
}

/// A random layout in which `target` is not yet reached.
pub fn start_room<R: Rng + ?Sized>(rng: &mut R, target: OptionTarget) -> Room {
    loop {
        let room = random_room(rng);
        if !target.reached(&room.to_state()) {
            return room;
        }
    }
}

/// One trajectory of `policy` toward `target` from a fresh random layout, at most `max_steps`
/// long (`max_steps` ≥ 1).
pub fn option_trajectory<R: Rng + ?Sized>(
    rng: &mut R,
    target: OptionTarget,
    policy: SamplePolicy,
    max_steps: usize,
) -> Trajectory {
    let mut room = start_room(rng, target);
    let mut states = vec![room.to_state().to_vec()];
    let (mut actions, mut rewards) = (Vec::new(), Vec::new());
    let mut terminal = false;
    while actions.len() < max_steps.max(1) {
        let action = match policy {
            SamplePolicy::Optimal => target.toward(&room).unwrap_or(PlayAction::Interact),
            SamplePolicy::Random => {
                let a = rng.random_range(0..NUM_ACTIONS as u32);
                PlayAction::from_index(a).unwrap_or(PlayAction::Interact)
            }
        };
        apply(&mut room, action);
        let state = room.to_state();
        terminal = target.reached(&state);
        states.push(state.to_vec());
        actions.push(Action::Discrete(action.index()));
        rewards.push(STEP_REWARD);
        if terminal {
            break;
        }
    }
    Trajectory {
        id: String::new(),
        source: format!("playroom-{}", policy.name()),
        env: "playroom".into(),
        states,
        actions,
        rewards,
        terminal,
        modes: vec![],
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::playroom::state::{Effector, Object};
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn optimal_trajectories_reach_the_target_by_a_shortest_path() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for target in OptionTarget::all() {
            let t = option_trajectory(&mut rng, target, SamplePolicy::Optimal, 1000);
            assert!(t.validate().is_ok());
            assert!(t.terminal, "{target:?}");
            assert!(target.reached(t.states.last().unwrap()));
            assert!(
                t.states[..t.states.len() - 1]
                    .iter()
                    .all(|s| !target.reached(s))
            );
            // no move is wasted: at most one lattice trip across the room per axis
            assert!(t.actions.len() <= 2 * 20 + 2, "{}", t.actions.len());
            assert!(t.rewards.iter().all(|&r| r == STEP_REWARD));
        }
    }

    #[test]
    fn random_trajectories_are_cut_or_reach_the_target() {
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let target = OptionTarget {
            effector: Effector::Hand,
            object: Object::Ball,
        };
        let mut lengths = Vec::new();
        for _ in 0..20 {
            let t = option_trajectory(&mut rng, target, SamplePolicy::Random, 300);
            assert!(t.validate().is_ok());
            assert_eq!(t.terminal, target.reached(t.states.last().unwrap()));
            assert!(t.terminal || t.actions.len() == 300);
            lengths.push(t.actions.len());
        }
        // random actions are not all the same: lengths vary
        assert!(lengths.iter().any(|&l| l != lengths[0]));
    }

    #[test]
    fn the_same_seed_gives_the_same_trajectory() {
        let target = OptionTarget::all()[7];
        let a = option_trajectory(
            &mut ChaCha8Rng::seed_from_u64(9),
            target,
            SamplePolicy::Random,
            200,
        );
        let b = option_trajectory(
            &mut ChaCha8Rng::seed_from_u64(9),
            target,
            SamplePolicy::Random,
            200,
        );
        assert_eq!(a, b);
    }
}
