//! The flat learner on a small environment with a known solution: a 1-D corridor where the
//! agent must walk right to the goal. It must learn to do so, and respect the step cap.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use skillbus_learn::{FlatConfig, FlatLearner, TraceKind};
use skillbus_wire::msg::{Action, ActionSpace, EnvSpec, Observation, Transition, VarSpec};
use skillbus_wire::{Env, EnvError};

/// Position in [0, 1], actions left/right move 0.1, the goal is x ≥ 1 (reward 0 there, −1 per
/// step otherwise). The optimal return from x = 0 is −9 (10 steps, the last one reaching it).
struct Corridor {
    spec: EnvSpec,
    x: f64,
    t: u64,
    episode: u64,
}

impl Corridor {
    fn new() -> Corridor {
        Corridor {
            spec: EnvSpec {
                envs: 1,
                kind: "corridor".into(),
                variables: vec![VarSpec {
                    name: "x".into(),
                    low: 0.0,
                    high: 1.0,
                }],
                actions: ActionSpace::Discrete {
                    names: vec!["left".into(), "right".into()],
                },
                abstractions: vec![],
                geometry: None,
                max_steps: None,
                dt: None,
            },
            x: 0.0,
            t: 0,
            episode: 0,
        }
    }
}

impl Env for Corridor {
    fn spec(&self) -> &EnvSpec {
        &self.spec
    }
    fn reset(&mut self, _seed: Option<u64>) -> Result<Observation, EnvError> {
        self.x = 0.0;
        self.t = 0;
        self.episode += 1;
        Ok(Observation {
            episode: self.episode,
            state: vec![self.x],
        })
    }
    fn step(&mut self, action: &Action) -> Result<Transition, EnvError> {
        let Action::Discrete(a) = action else {
            return Err(EnvError::InvalidAction("discrete only".into()));
        };
        let state = vec![self.x];
        self.x = (self.x + if *a == 1 { 0.1 } else { -0.1 }).clamp(0.0, 1.0);
        // Snap to the grid so floating-point drift cannot hide the goal.
        self.x = (self.x * 10.0).round() / 10.0;
        let terminal = self.x >= 1.0;
        self.t += 1;
        Ok(Transition {
            episode: self.episode,
            t: self.t - 1,
            state,
            action: action.clone(),
            reward: if terminal { 0.0 } else { -1.0 },
            next_state: vec![self.x],
            terminal,
            truncated: false,
        })
    }
}

fn config() -> FlatConfig {
    FlatConfig {
        order: 8,
        alpha: 0.1,
        gamma: 1.0,
        lambda: 0.9,
        epsilon: 0.0,
        traces: TraceKind::Replacing,
        max_steps: 500,
    }
}

#[test]
fn learns_to_walk_to_the_goal() {
    let mut env = Corridor::new();
    let mut learner = FlatLearner::new(env.spec(), config(), 7).unwrap();
    let returns: Vec<f64> = (0..200)
        .map(|_| learner.episode(&mut env, None).unwrap().ret)
        .collect();
    let last: f64 = returns[190..].iter().sum::<f64>() / 10.0;
    assert!(last >= -10.0, "last returns {:?}", &returns[190..]);
    assert!(returns[0] < last, "first {} last {last}", returns[0]);
}

#[test]
fn the_step_cap_cuts_an_episode() {
    let mut env = Corridor::new();
    // Never explores and starts with zero values: ties break at random, so the first episode
    // wanders; the cap must end it.
    let mut learner = FlatLearner::new(
        env.spec(),
        FlatConfig {
            max_steps: 3,
            ..config()
        },
        1,
    )
    .unwrap();
    let rec = learner.episode(&mut env, None).unwrap();
    assert_eq!(rec.steps, 3);
    assert_eq!(rec.ret, -3.0);
}

#[test]
fn continuous_action_spaces_are_refused() {
    let mut spec = Corridor::new().spec;
    spec.actions = ActionSpace::Continuous {
        dims: vec![VarSpec {
            name: "u".into(),
            low: -1.0,
            high: 1.0,
        }],
    };
    let err = FlatLearner::new(&spec, config(), 1).unwrap_err();
    assert!(err.to_string().contains("discrete"), "{err}");
}
