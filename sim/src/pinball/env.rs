//! Pinball as a [`skillbus_wire::Env`]: options, spec, episodes, rewards and step cap.

use crate::episode::EpisodeClock;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use skillbus_wire::msg::{Action, ActionSpace, EnvSpec, Observation, Transition, VarSpec};
use skillbus_wire::{Env, EnvError};

use super::config::PinballConfig;
use super::geometry::Table;
use super::physics::{self, Ball, Rules, Thrust};

/// Reward for reaching the goal (it replaces the step's cost).
pub const GOAL_REWARD: f64 = 10_000.0;

/// Everything a [`Pinball`] changes while it runs (ball, episode clock, start-point RNG), so
/// [`Pinball::restore`] puts it back exactly where [`Pinball::snapshot`] found it: planners
/// simulate ahead on the environment itself and come back.
#[derive(Debug, Clone, PartialEq)]
pub struct PinballSnapshot {
    ball: Ball,
    clock: EpisodeClock,
    rng: ChaCha8Rng,
}

/// How a [`Pinball`] runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct PinballOptions {
    /// Java (default) or RLPy rules.
    pub rules: Rules,
    /// Seed of the start-point RNG used by resets without a seed of their own.
    pub seed: u64,
    /// Episode step cap: the step that reaches it is `truncated` (0 behaves like 1).
    pub max_steps: Option<u64>,
}

/// The Pinball domain (seed §3.3) with the reference physics of DESIGN.md §6.
///
/// State `[x, y, ẋ, ẏ]`; actions `+x`, `+y`, `-x`, `-y`, `none` (indices 0–4); reward −1 for
/// `none`, −5 for a thrust, +10000 on reaching the goal, which ends the episode (`terminal`).
/// With a step cap the step that reaches it ends the episode as `truncated` instead.
///
/// The spec declares `x, y ∈ [0, 1]` and `ẋ, ẏ ∈ [−c, c]` with `c` the thrust clip (1 for Java
/// rules, 2 for RLPy). These are feature-scaling bounds, not hard limits: a collision can turn
/// a clipped velocity into one with a component up to `c·√2`, and the velocity after a bounce
/// is not clipped again until the next thrust. Consumers that scale to `[0, 1]` clamp values
/// outside the declared bounds to the bounds (see [`VarSpec`]).
#[derive(Debug, Clone)]
pub struct Pinball {
    config: PinballConfig,
    table: Table,
    options: PinballOptions,
    spec: EnvSpec,
    rng: ChaCha8Rng,
    ball: Ball,
    clock: EpisodeClock,
}

impl Pinball {
    /// A Pinball environment on `config`; call [`Env::reset`] before stepping.
    pub fn new(config: PinballConfig, options: PinballOptions) -> Self {
        let table = Table::new(&config);
        let spec = spec(&config, &options);
        Pinball {
            table,
            spec,
            rng: ChaCha8Rng::seed_from_u64(options.seed),
            ball: Ball::default(),
            clock: EpisodeClock::new(options.max_steps),
            config,
            options,
        }
    }

    /// The configuration.
    pub fn config(&self) -> &PinballConfig {
        &self.config
    }

    /// The options.
    pub fn options(&self) -> &PinballOptions {
        &self.options
    }

    /// The current state `[x, y, ẋ, ẏ]`.
    pub fn state(&self) -> [f64; 4] {
        self.ball.to_array()
    }

    /// Steps taken in the current episode.
    pub fn t(&self) -> u64 {
        self.clock.t()
    }

    /// The exact run-time state: ball, episode clock and start-point RNG.
    pub fn snapshot(&self) -> PinballSnapshot {
        PinballSnapshot {
            ball: self.ball,
            clock: self.clock,
            rng: self.rng.clone(),
        }
    }

    /// Returns to a [`snapshot`](Self::snapshot) of this environment (or of one with the same
    /// table and options): every later step and reset is bit for bit what it was after the
    /// snapshot was taken.
    pub fn restore(&mut self, snapshot: &PinballSnapshot) {
        self.ball = snapshot.ball;
        self.clock = snapshot.clock;
        self.rng.clone_from(&snapshot.rng);
    }

    /// Starts a new episode from a given state instead of a start point (for tests and
    /// demonstrations). The state is used as given.
    pub fn reset_to(&mut self, state: [f64; 4]) -> Observation {
        let episode = self.clock.begin();
        self.ball = Ball::from_array(state);
        Observation {
            episode,
            state: state.to_vec(),
        }
    }

    /// The start point a reset uses: random (Java) or the first (RLPy).
    fn start_index(&mut self, seed: Option<u64>) -> usize {
        let n = self.config.starts().len() as u64;
        if !self.options.rules.random_start() || n <= 1 {
            return 0;
        }
        let index = match seed {
            Some(s) => ChaCha8Rng::seed_from_u64(s).random_range(0..n),
            None => self.rng.random_range(0..n),
        };
        index as usize
    }
}

/// The spec for a configuration and options.
fn spec(config: &PinballConfig, options: &PinballOptions) -> EnvSpec {
    let clip = options.rules.clip();
    let var = |name: &str, low: f64, high: f64| VarSpec {
        name: name.to_owned(),
        low,
        high,
    };
    EnvSpec {
        envs: 1,
        kind: "pinball".to_owned(),
        variables: vec![
            var("x", 0.0, 1.0),
            var("y", 0.0, 1.0),
            var("xdot", -clip, clip),
            var("ydot", -clip, clip),
        ],
        actions: ActionSpace::Discrete {
            names: Thrust::NAMES.iter().map(|n| (*n).to_owned()).collect(),
        },
        abstractions: vec![],
        geometry: Some(config.geometry()),
        max_steps: options.max_steps,
        dt: None,
    }
}

impl Env for Pinball {
    fn spec(&self) -> &EnvSpec {
        &self.spec
    }

    fn reset(&mut self, seed: Option<u64>) -> Result<Observation, EnvError> {
        let index = self.start_index(seed);
        let [x, y] = self
            .config
            .starts()
            .get(index)
            .copied()
            .unwrap_or([0.5, 0.5]);
        Ok(self.reset_to([x, y, 0.0, 0.0]))
    }

    fn step(&mut self, action: &Action) -> Result<Transition, EnvError> {
        self.spec
            .actions
            .check(action)
            .map_err(EnvError::InvalidAction)?;
        let thrust = match action {
            Action::Discrete(a) => Thrust::from_index(*a),
            Action::Continuous(_) => None,
        };
        let Some(thrust) = thrust else {
            return Err(EnvError::InvalidAction(format!(
                "{action:?} is not a Pinball action"
            )));
        };
        let episode = self.clock.running()?;
        let state = self.ball.to_array();
        let terminal = physics::step(&self.table, self.options.rules, &mut self.ball, thrust);
        let (t, truncated) = self.clock.step(terminal);
        Ok(Transition {
            episode,
            t,
            state: state.to_vec(),
            action: action.clone(),
            reward: if terminal { GOAL_REWARD } else { thrust.cost() },
            next_state: self.ball.to_array().to_vec(),
            terminal,
            truncated,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pinball(name: &str, options: PinballOptions) -> Pinball {
        Pinball::new(PinballConfig::builtin(name).unwrap(), options)
    }

    #[test]
    fn spec_declares_variables_actions_geometry() {
        let p = pinball("simple", PinballOptions::default());
        let s = p.spec();
        assert_eq!(s.kind, "pinball");
        let names: Vec<_> = s.variables.iter().map(|v| v.name.as_str()).collect();
        assert_eq!(names, ["x", "y", "xdot", "ydot"]);
        assert_eq!((s.variables[2].low, s.variables[2].high), (-1.0, 1.0));
        assert_eq!(
            s.actions,
            ActionSpace::Discrete {
                names: vec![
                    "+x".into(),
                    "+y".into(),
                    "-x".into(),
                    "-y".into(),
                    "none".into()
                ]
            }
        );
        assert_eq!(s.geometry.as_ref().map(|g| g.polygons.len()), Some(10));
        let r = pinball(
            "simple",
            PinballOptions {
                rules: Rules::Rlpy,
                max_steps: Some(7),
                ..Default::default()
            },
        );
        assert_eq!(
            (r.spec().variables[3].low, r.spec().variables[3].high),
            (-2.0, 2.0)
        );
        assert_eq!(r.spec().max_steps, Some(7));
    }

    #[test]
    fn errors_before_reset_and_for_bad_actions() {
        let mut p = pinball("simple", PinballOptions::default());
        assert!(matches!(
            p.step(&Action::Discrete(0)),
            Err(EnvError::NotReset)
        ));
        p.reset(None).unwrap();
        assert!(matches!(
            p.step(&Action::Discrete(5)),
            Err(EnvError::InvalidAction(_))
        ));
        assert!(matches!(
            p.step(&Action::Continuous(vec![0.0])),
            Err(EnvError::InvalidAction(_))
        ));
        let tr = p.step(&Action::Discrete(4)).unwrap();
        assert_eq!((tr.episode, tr.t, tr.reward), (0, 0, -1.0));
        assert_eq!(tr.state, vec![0.2, 0.9, 0.0, 0.0]);
    }

    #[test]
    fn restore_replays_steps_and_resets_bit_for_bit() {
        let options = PinballOptions {
            seed: 5,
            max_steps: Some(40),
            ..Default::default()
        };
        let mut p = pinball("hard-two", options);
        p.reset(None).unwrap();
        for a in [0, 1, 1, 4] {
            p.step(&Action::Discrete(a)).unwrap();
        }
        let snap = p.snapshot();
        // Bounces, the step cap, and resets from the RNG after the snapshot.
        let run = |p: &mut Pinball| {
            let mut out = Vec::new();
            for k in 0..120u32 {
                let tr = match p.step(&Action::Discrete((k * 7 + k / 3) % 5)) {
                    Ok(tr) => tr,
                    Err(EnvError::EpisodeOver { .. }) => {
                        let o = p.reset(None).unwrap();
                        out.push((o.episode, o.state.iter().map(|v| v.to_bits()).collect()));
                        continue;
                    }
                    Err(e) => panic!("{e}"),
                };
                let bits: Vec<u64> = tr.next_state.iter().map(|v| v.to_bits()).collect();
                out.push((tr.t, bits));
            }
            out
        };
        let first = run(&mut p);
        assert!(
            first.iter().any(|(_, s)| s.len() == 4 && s[2] != 0),
            "the ball moved"
        );
        let after = p.snapshot();
        p.restore(&snap);
        assert_eq!(p.snapshot(), snap);
        assert_eq!(run(&mut p), first);
        assert_eq!(p.snapshot(), after);
        // A snapshot also carries over to a fresh environment on the same table.
        let mut q = pinball("hard-two", options);
        q.restore(&snap);
        assert_eq!(run(&mut q), first);
    }

    #[test]
    fn episodes_count_up() {
        let mut p = pinball("simple", PinballOptions::default());
        assert_eq!(p.reset(None).unwrap().episode, 0);
        p.step(&Action::Discrete(1)).unwrap();
        let o = p.reset(Some(3)).unwrap();
        assert_eq!((o.episode, p.t()), (1, 0));
        assert_eq!(o.state, vec![0.2, 0.9, 0.0, 0.0]);
    }
}
