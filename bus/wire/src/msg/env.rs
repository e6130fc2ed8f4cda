//! Environment messages: the spec an environment declares, and what reset and step exchange.

use serde::{Deserialize, Serialize};

use super::skill::Abstraction;

/// One state variable: its name and the bounds used for feature scaling.
///
/// Values may leave the bounds (Pinball's velocities do after collisions); consumers that scale
/// to `[0, 1]` clamp (see `skillbus-learn`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct VarSpec {
    pub name: String,
    pub low: f64,
    pub high: f64,
}

/// The actions an environment accepts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub enum ActionSpace {
    /// `n` discrete actions, indexed `0..names.len()`.
    Discrete { names: Vec<String> },
    /// A continuous vector, one bounded component per entry.
    Continuous { dims: Vec<VarSpec> },
}

impl ActionSpace {
    /// Checks that `action` belongs to this space; the error says why not.
    pub fn check(&self, action: &Action) -> Result<(), String> {
        match (self, action) {
            (ActionSpace::Discrete { names }, Action::Discrete(a)) => {
                if (*a as usize) < names.len() {
                    Ok(())
                } else {
                    Err(format!(
                        "action {a} out of range: {} discrete actions",
                        names.len()
                    ))
                }
            }
            (ActionSpace::Continuous { dims }, Action::Continuous(v)) => {
                if v.len() != dims.len() {
                    Err(format!(
                        "action has {} components, expected {}",
                        v.len(),
                        dims.len()
                    ))
                } else if v.iter().any(|x| !x.is_finite()) {
                    Err("action has a non-finite component".to_owned())
                } else {
                    Ok(())
                }
            }
            (ActionSpace::Discrete { .. }, Action::Continuous(_)) => {
                Err("continuous action sent to a discrete action space".to_owned())
            }
            (ActionSpace::Continuous { .. }, Action::Discrete(_)) => {
                Err("discrete action sent to a continuous action space".to_owned())
            }
        }
    }
}

/// A closed polygon in the unit square (drawing only).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Polygon {
    pub points: Vec<[f64; 2]>,
}

/// 2-D geometry of an environment, for dashboards and recordings to draw, and for controllers
/// that localise features (the Red Room's).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Geometry {
    pub polygons: Vec<Polygon>,
    /// Named circles (`ball`, `target`, …): name, centre, radius.
    pub circles: Vec<(String, [f64; 2], f64)>,
    /// The drawing's frame `[x_min, y_min, x_max, y_max]`; `None` is the unit square.
    #[serde(default)]
    pub bounds: Option<[f64; 4]>,
    /// Task features (objects on walls, door entrances) with their type and pose.
    #[serde(default)]
    pub features: Vec<Feature>,
}

/// A task feature of a room: a typed object on a wall (or a door's entrance), its centroid,
/// the unit normal of its wall pointing into the room, and its centroid's height.
///
/// `kind` is what skills bind to: a skill learned on one room's `button` applies to every
/// feature of kind `button` in another room (seed §6.1.2.2).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Feature {
    /// Unique within the room, e.g. `button` or `button-2`.
    pub name: String,
    /// The object type, e.g. `button`, `handle`, `lever`, `switch`, `entrance`.
    pub kind: String,
    pub position: [f64; 2],
    pub normal: [f64; 2],
    pub height: f64,
}

/// What an environment declares about itself.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct EnvSpec {
    /// Environment kind, e.g. `pinball`.
    pub kind: String,
    pub variables: Vec<VarSpec>,
    pub actions: ActionSpace,
    /// The abstraction library this environment offers (seed ch. 4); may be empty.
    pub abstractions: Vec<Abstraction>,
    pub geometry: Option<Geometry>,
    /// Episode step cap, if any.
    pub max_steps: Option<u64>,
    /// Simulated seconds per step, when every step lasts the same (the Red Room's `1/hz`);
    /// `None` when steps are not a fixed time (Pinball's are 20 physics substeps of no stated
    /// duration).
    #[serde(default)]
    pub dt: Option<f64>,
    /// Environments behind this spec: a simulator serving `--envs N` has `N` slots, each an
    /// independent environment stepped on `sim/{env}/batch`; in process and by default 1.
    #[serde(default = "one", skip_serializing_if = "is_one")]
    #[schemars(default = "one")]
    pub envs: u32,
}

fn one() -> u32 {
    1
}

fn is_one(n: &u32) -> bool {
    *n == 1
}

/// Start a new episode; `seed` makes the start state reproducible.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Reset {
    pub seed: Option<u64>,
}

/// The state an episode starts in.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Observation {
    /// Episode counter of the environment (starts at 0, +1 per reset).
    pub episode: u64,
    pub state: Vec<f64>,
}

/// A discrete action index or a continuous action vector.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub enum Action {
    Discrete(u32),
    Continuous(Vec<f64>),
}

/// One step over the bus: the action, and where the client believes the episode is.
///
/// The server refuses a request whose `episode`/`t` do not match its own, so two clients that
/// share one simulator by mistake get an error instead of interleaved episodes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct StepRequest {
    pub episode: u64,
    pub t: u64,
    pub action: Action,
}

/// One step of experience: `state --action--> next_state` with its reward.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Transition {
    pub episode: u64,
    /// Step index within the episode; the first step is `t = 0`.
    pub t: u64,
    pub state: Vec<f64>,
    pub action: Action,
    pub reward: f64,
    pub next_state: Vec<f64>,
    /// The episode ended in an absorbing state (goal reached).
    pub terminal: bool,
    /// The episode was cut by the step cap (not absorbing).
    pub truncated: bool,
}

impl Transition {
    /// The episode is over, whether by reaching a terminal state or by the step cap.
    pub fn done(&self) -> bool {
        self.terminal || self.truncated
    }

    /// A Pinball-shaped transition (state `x, y, xdot, ydot`, a discrete action): the payload
    /// of the codec and bus benchmarks and of tests that need one of realistic size.
    pub fn example() -> Transition {
        Transition {
            episode: 12,
            t: 345,
            state: vec![0.2312, 0.8731, 0.4412, -0.9123],
            action: Action::Discrete(2),
            reward: -5.0,
            next_state: vec![0.2342, 0.8701, 0.4392, -0.9077],
            terminal: false,
            truncated: false,
        }
    }
}

/// A whole episode, column-wise: `states` has one more entry than `actions` and `rewards`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Trajectory {
    pub id: String,
    /// Who produced it (a demonstrator, an agent, a controller).
    pub source: String,
    pub env: String,
    pub states: Vec<Vec<f64>>,
    pub actions: Vec<Action>,
    pub rewards: Vec<f64>,
    /// The last state is absorbing.
    pub terminal: bool,
    /// Per action, the motor modality that chose it (e.g. `wheels`, `endpoint`); empty when
    /// not known. CST forces a changepoint wherever it changes (seed §5.4).
    #[serde(default)]
    pub modes: Vec<String>,
}

/// Why a [`Trajectory`] is malformed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TrajectoryError {
    #[error(
        "trajectory has {states} states for {actions} actions and {rewards} rewards (need states = actions + 1 = rewards + 1)"
    )]
    Lengths {
        states: usize,
        actions: usize,
        rewards: usize,
    },
    #[error("state {index} has {got} variables, state 0 has {expected}")]
    Dimension {
        index: usize,
        got: usize,
        expected: usize,
    },
    #[error("state {0} has a non-finite value")]
    NonFinite(usize),
    #[error("trajectory has {modes} modes for {actions} actions (need one per action, or none)")]
    Modes { modes: usize, actions: usize },
}

impl Trajectory {
    /// Builds a trajectory from consecutive transitions of one episode.
    pub fn from_transitions(id: String, source: String, env: String, steps: &[Transition]) -> Self {
        let mut states = Vec::with_capacity(steps.len() + 1);
        if let Some(first) = steps.first() {
            states.push(first.state.clone());
        }
        states.extend(steps.iter().map(|s| s.next_state.clone()));
        Trajectory {
            id,
            source,
            env,
            states,
            actions: steps.iter().map(|s| s.action.clone()).collect(),
            rewards: steps.iter().map(|s| s.reward).collect(),
            terminal: steps.last().is_some_and(|s| s.terminal),
            modes: vec![],
        }
    }

    /// Checks the column lengths, dimensions and finiteness.
    pub fn validate(&self) -> Result<(), TrajectoryError> {
        let (s, a, r) = (self.states.len(), self.actions.len(), self.rewards.len());
        if s != a + 1 || a != r {
            return Err(TrajectoryError::Lengths {
                states: s,
                actions: a,
                rewards: r,
            });
        }
        if !self.modes.is_empty() && self.modes.len() != a {
            return Err(TrajectoryError::Modes {
                modes: self.modes.len(),
                actions: a,
            });
        }
        let expected = self.states[0].len();
        for (index, st) in self.states.iter().enumerate() {
            if st.len() != expected {
                return Err(TrajectoryError::Dimension {
                    index,
                    got: st.len(),
                    expected,
                });
            }
            if st.iter().any(|x| !x.is_finite()) {
                return Err(TrajectoryError::NonFinite(index));
            }
        }
        Ok(())
    }
}
