//! Model-predictive control with the cross-entropy method over discrete action sequences.
//!
//! A plan is a sequence of `blocks` actions, each held for `repeat` steps (horizon
//! `blocks · repeat`). To choose what to do, the planner saves the environment
//! ([`Snapshot`]), and for `iterations` rounds samples `population` plans from one categorical
//! distribution per block, scores each by simulating it on the environment from the saved state
//! (the sum of rewards, plus the caller's value of the state the rollout ends in unless it ended
//! in a terminal state), and refits the distributions to the `elites` best. The best plan seen
//! is always among the candidates, so its score never drops. The first `execute` blocks of the
//! best plan are returned; the rest of the plan and the distributions are shifted forward as
//! the next call's warm start. The environment is restored before returning.

use rand::Rng;
use skillbus_wire::Env;
use skillbus_wire::msg::{Action, ActionSpace};

use crate::error::DemoError;
use crate::snapshot::Snapshot;

/// The planner's settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlannerConfig {
    /// Decisions per plan.
    pub blocks: usize,
    /// Steps each decision is held for.
    pub repeat: usize,
    /// Plans sampled per iteration.
    pub population: usize,
    /// Best plans the distributions are refitted to.
    pub elites: usize,
    /// Sample-score-refit rounds per decision.
    pub iterations: usize,
    /// Weight of the elite frequencies in the refit (the rest keeps the old probabilities).
    pub smoothing: f64,
    /// Floor of every action's probability after a refit, so no action is ruled out.
    pub min_prob: f64,
    /// Blocks of the best plan executed before replanning.
    pub execute: usize,
}

impl Default for PlannerConfig {
    /// Tuned on the hard Pinball tables: a 60-step horizon in blocks of 3.
    fn default() -> Self {
        PlannerConfig {
            blocks: 20,
            repeat: 3,
            population: 64,
            elites: 8,
            iterations: 3,
            smoothing: 0.7,
            min_prob: 0.02,
            execute: 1,
        }
    }
}

impl PlannerConfig {
    /// Steps simulated per plan.
    pub fn horizon(&self) -> usize {
        self.blocks * self.repeat
    }

    fn check(&self) -> Result<(), DemoError> {
        let bad = |what: &str| Err(DemoError::Config(what.to_owned()));
        if self.blocks == 0 || self.repeat == 0 || self.iterations == 0 {
            return bad("blocks, repeat and iterations must be at least 1");
        }
        if self.population < 2 || self.elites == 0 || self.elites > self.population {
            return bad("need population ≥ 2 and 1 ≤ elites ≤ population");
        }
        if self.execute == 0 || self.execute > self.blocks {
            return bad("execute must be between 1 and blocks");
        }
        if !(self.smoothing > 0.0 && self.smoothing <= 1.0) {
            return bad("smoothing must be in (0, 1]");
        }
        if !(0.0..1.0).contains(&self.min_prob) {
            return bad("min_prob must be in [0, 1)");
        }
        Ok(())
    }
}

/// The cross-entropy planner and its warm start.
#[derive(Debug, Clone)]
pub struct Planner {
    config: PlannerConfig,
    actions: usize,
    /// Per block, the probability of each action.
    probs: Vec<Vec<f64>>,
    /// The best plan of the last call, shifted (empty at first).
    best: Vec<u32>,
    /// Score of the best plan of the last call.
    last_score: f64,
}

impl Planner {
    /// A planner for an action space of `actions` discrete actions.
    ///
    /// # Errors
    /// [`DemoError::Config`] for settings out of range or fewer than 1 action.
    pub fn new(config: PlannerConfig, actions: usize) -> Result<Planner, DemoError> {
        config.check()?;
        if actions == 0 {
            return Err(DemoError::Config("no actions".to_owned()));
        }
        Ok(Planner {
            probs: vec![vec![1.0 / actions as f64; actions]; config.blocks],
            config,
            actions,
            best: Vec::new(),
            last_score: f64::NEG_INFINITY,
        })
    }

    /// A planner for an environment's (discrete) action space.
    ///
    /// # Errors
    /// [`DemoError::NotDiscrete`] for continuous actions, or as [`Planner::new`].
    pub fn for_env<E: Env>(config: PlannerConfig, env: &E) -> Result<Planner, DemoError> {
        match &env.spec().actions {
            ActionSpace::Discrete { names } => Planner::new(config, names.len()),
            ActionSpace::Continuous { .. } => Err(DemoError::NotDiscrete),
        }
    }

    /// The settings.
    pub fn config(&self) -> &PlannerConfig {
        &self.config
    }

    /// Score of the plan the last [`next_actions`](Self::next_actions) chose.
    pub fn last_score(&self) -> f64 {
        self.last_score
    }

    /// Forgets the warm start (for a new episode).
    pub fn reset(&mut self) {
        let uniform = 1.0 / self.actions as f64;
        for p in &mut self.probs {
            p.fill(uniform);
        }
        self.best.clear();
        self.last_score = f64::NEG_INFINITY;
    }

    /// Plans from the environment's current state and returns the actions to take now (the
    /// first `execute · repeat` steps of the best plan, fewer if it reaches a terminal state
    /// sooner). The environment is left as it was.
    ///
    /// # Errors
    /// The environment's errors (e.g. a step after the episode ended).
    pub fn next_actions<E, V, R>(
        &mut self,
        env: &mut E,
        value: V,
        rng: &mut R,
    ) -> Result<Vec<u32>, DemoError>
    where
        E: Env + Snapshot,
        V: Fn(&[f64]) -> f64,
        R: Rng + ?Sized,
    {
        let c = self.config;
        let saved = env.snapshot();
        let mut best = std::mem::take(&mut self.best);
        best.resize(c.blocks, 0);
        let mut best_score = f64::NEG_INFINITY;
        let mut best_steps = c.horizon();
        let mut plans: Vec<Vec<u32>> = vec![vec![0; c.blocks]; c.population];
        let mut scored: Vec<(f64, usize)> = Vec::with_capacity(c.population);
        for _ in 0..c.iterations {
            scored.clear();
            for (i, plan) in plans.iter_mut().enumerate() {
                if i == 0 {
                    plan.copy_from_slice(&best);
                } else {
                    for (b, a) in plan.iter_mut().enumerate() {
                        *a = sample(&self.probs[b], rng);
                    }
                }
                let (score, steps) = rollout(env, &saved, plan, c.repeat, &value);
                let score = score?;
                if score > best_score {
                    best_score = score;
                    best_steps = steps;
                    best.copy_from_slice(plan);
                }
                scored.push((score, i));
            }
            // Best first; ties by candidate index, so the refit is deterministic.
            scored.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
            self.refit(&plans, &scored[..c.elites]);
        }
        env.restore(&saved);
        let take = (c.execute * c.repeat).min(best_steps);
        let actions: Vec<u32> = (0..take).map(|t| best[t / c.repeat]).collect();
        // Shift the warm start by the executed blocks.
        best.drain(..c.execute);
        let last = best.last().copied().unwrap_or(0);
        best.resize(c.blocks, last);
        self.probs.rotate_left(c.execute);
        let uniform = 1.0 / self.actions as f64;
        for p in self.probs.iter_mut().rev().take(c.execute) {
            p.fill(uniform);
        }
        self.best = best;
        self.last_score = best_score;
        Ok(actions)
    }

    /// Moves each block's probabilities towards the elites' action frequencies.
    fn refit(&mut self, plans: &[Vec<u32>], elites: &[(f64, usize)]) {
        let c = self.config;
        let w = 1.0 / elites.len() as f64;
        for (b, probs) in self.probs.iter_mut().enumerate() {
            let mut freq = vec![0.0; self.actions];
            for &(_, i) in elites {
                freq[plans[i][b] as usize] += w;
            }
            let mut total = 0.0;
            for (p, f) in probs.iter_mut().zip(&freq) {
                *p = (c.smoothing * f + (1.0 - c.smoothing) * *p).max(c.min_prob);
                total += *p;
            }
            for p in probs.iter_mut() {
                *p /= total;
            }
        }
    }
}

/// An action drawn from `probs` (which sum to 1).
fn sample<R: Rng + ?Sized>(probs: &[f64], rng: &mut R) -> u32 {
    let u: f64 = rng.random();
    let mut acc = 0.0;
    for (a, p) in probs.iter().enumerate() {
        acc += p;
        if u < acc {
            return a as u32;
        }
    }
    probs.len().saturating_sub(1) as u32
}

/// Simulates `plan` from `saved`: (return plus the value of the end state unless terminal,
/// steps taken).
fn rollout<E, V>(
    env: &mut E,
    saved: &E::State,
    plan: &[u32],
    repeat: usize,
    value: &V,
) -> (Result<f64, DemoError>, usize)
where
    E: Env + Snapshot,
    V: Fn(&[f64]) -> f64,
{
    env.restore(saved);
    let mut total = 0.0;
    let mut steps = 0;
    let mut last: Option<Vec<f64>> = None;
    for &a in plan {
        for _ in 0..repeat {
            let tr = match env.step(&Action::Discrete(a)) {
                Ok(tr) => tr,
                Err(e) => return (Err(e.into()), steps),
            };
            steps += 1;
            total += tr.reward;
            if tr.terminal {
                return (Ok(total), steps);
            }
            let truncated = tr.truncated;
            last = Some(tr.next_state);
            if truncated {
                return (Ok(total + last.as_deref().map_or(0.0, value)), steps);
            }
        }
    }
    (Ok(total + last.as_deref().map_or(0.0, value)), steps)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;
    use skillbus_wire::EnvError;
    use skillbus_wire::msg::{EnvSpec, Observation, Transition};

    /// A walk on the integers from 0: actions −1, 0, +1; reward −1 a step, +100 on reaching
    /// `goal` (terminal).
    #[derive(Debug)]
    struct Line {
        spec: EnvSpec,
        x: i64,
        goal: i64,
    }

    impl Line {
        fn new(goal: i64) -> Line {
            Line {
                spec: EnvSpec {
                    envs: 1,
                    kind: "line".into(),
                    variables: vec![],
                    actions: ActionSpace::Discrete {
                        names: vec!["-".into(), "0".into(), "+".into()],
                    },
                    abstractions: vec![],
                    geometry: None,
                    max_steps: None,
                    dt: None,
                },
                x: 0,
                goal,
            }
        }
    }

    impl Env for Line {
        fn spec(&self) -> &EnvSpec {
            &self.spec
        }
        fn reset(&mut self, _: Option<u64>) -> Result<Observation, EnvError> {
            self.x = 0;
            Ok(Observation {
                episode: 0,
                state: vec![0.0],
            })
        }
        fn step(&mut self, action: &Action) -> Result<Transition, EnvError> {
            let Action::Discrete(a) = action else {
                return Err(EnvError::InvalidAction("continuous".into()));
            };
            let state = vec![self.x as f64];
            self.x += i64::from(*a) - 1;
            let terminal = self.x == self.goal;
            Ok(Transition {
                episode: 0,
                t: 0,
                state,
                action: action.clone(),
                reward: if terminal { 100.0 } else { -1.0 },
                next_state: vec![self.x as f64],
                terminal,
                truncated: false,
            })
        }
    }

    impl Snapshot for Line {
        type State = i64;
        fn snapshot(&self) -> i64 {
            self.x
        }
        fn restore(&mut self, x: &i64) {
            self.x = *x;
        }
    }

    fn config() -> PlannerConfig {
        PlannerConfig {
            blocks: 6,
            repeat: 1,
            population: 30,
            elites: 5,
            iterations: 4,
            ..PlannerConfig::default()
        }
    }

    #[test]
    fn walks_straight_to_a_goal_inside_the_horizon_and_restores_the_env() {
        let mut env = Line::new(-4);
        let mut planner = Planner::for_env(config(), &env).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let acts = planner.next_actions(&mut env, |_| 0.0, &mut rng).unwrap();
        assert_eq!(env.x, 0, "restored");
        assert_eq!(acts, [0]);
        // The best plan found reaches the goal in 4 steps: 100 − 3.
        assert_eq!(planner.last_score(), 97.0);
        let mut steps = 0;
        while env.x != -4 && steps < 10 {
            let acts = planner.next_actions(&mut env, |_| 0.0, &mut rng).unwrap();
            for a in acts {
                env.step(&Action::Discrete(a)).unwrap();
                steps += 1;
            }
        }
        assert_eq!((env.x, steps), (-4, 4));
    }

    #[test]
    fn follows_the_value_beyond_the_horizon() {
        let mut env = Line::new(1000);
        let mut planner = Planner::for_env(config(), &env).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        for _ in 0..20 {
            for a in planner
                .next_actions(&mut env, |s| 10.0 * s[0], &mut rng)
                .unwrap()
            {
                env.step(&Action::Discrete(a)).unwrap();
            }
        }
        assert_eq!(env.x, 20);
    }

    #[test]
    fn rejects_bad_settings() {
        let bad = [
            PlannerConfig {
                elites: 0,
                ..config()
            },
            PlannerConfig {
                elites: 31,
                ..config()
            },
            PlannerConfig {
                execute: 7,
                ..config()
            },
            PlannerConfig {
                smoothing: 0.0,
                ..config()
            },
            PlannerConfig {
                min_prob: 1.0,
                ..config()
            },
            PlannerConfig {
                repeat: 0,
                ..config()
            },
        ];
        for c in bad {
            assert!(
                matches!(Planner::new(c, 3), Err(DemoError::Config(_))),
                "{c:?}"
            );
        }
        assert!(Planner::new(config(), 0).is_err());
    }

    #[test]
    fn sample_follows_the_probabilities() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let probs = [0.1, 0.0, 0.9];
        let mut counts = [0; 3];
        for _ in 0..10_000 {
            counts[sample(&probs, &mut rng) as usize] += 1;
        }
        assert_eq!(counts[1], 0);
        assert!((800..1200).contains(&counts[0]), "{counts:?}");
    }
}
