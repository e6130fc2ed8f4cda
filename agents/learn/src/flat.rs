//! The flat learner: Sarsa(λ) over a Fourier basis of the whole state, on any [`Env`] — the
//! seed's baseline agent without options (§3.3.1: Sarsa, γ = 1, ε = 0.01, 4th-order full
//! Fourier basis, α = 0.001 on the first Pinball instance).
//!
//! The same code runs an in-process simulator (experiments) and a [`skillbus_wire::env`]
//! `RemoteEnv` (a learner on another host): it only sees the `Env` trait.

use skillbus_wire::msg::{Action, ActionSpace, EnvSpec, FourierKind, FourierSpec, LinearPolicy};
use skillbus_wire::{Env, EnvError};

use crate::agent::Agent;
use crate::error::LearnError;
use crate::fourier::FourierBasis;
use crate::run::EpisodeRecord;
use crate::td::{TdConfig, TraceKind};

/// Parameters of the flat learner.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlatConfig {
    /// Order of the full Fourier basis over the state variables.
    pub order: u32,
    pub alpha: f64,
    pub gamma: f64,
    /// Trace decay. The seed says "Sarsa" with no λ for Pinball; 0 is that literal reading.
    pub lambda: f64,
    pub epsilon: f64,
    pub traces: TraceKind,
    /// Step cap per episode (the episode is cut, not terminal: the last update bootstraps).
    pub max_steps: u64,
}

impl FlatConfig {
    /// The seed's settings for the first Pinball instance (§3.3.1), with a 10 000-step cap.
    pub fn pinball() -> FlatConfig {
        FlatConfig {
            order: 4,
            alpha: 0.001,
            gamma: 1.0,
            lambda: 0.0,
            epsilon: 0.01,
            traces: TraceKind::Replacing,
            max_steps: 10_000,
        }
    }
}

/// Why the flat learner stopped.
#[derive(Debug, thiserror::Error)]
pub enum FlatError {
    #[error("the flat learner needs a discrete action space")]
    NotDiscrete,
    #[error(transparent)]
    Env(#[from] EnvError),
    #[error(transparent)]
    Learn(#[from] LearnError),
}

/// A Sarsa(λ) agent over a full Fourier basis of a state with these `bounds` and `actions`
/// discrete actions, with `config`'s order, step size, discount, trace and exploration (the
/// flat learner's, and the task level of learners with options).
///
/// # Errors
/// A bad basis or bad parameters.
pub fn sarsa_agent(
    bounds: Vec<(f64, f64)>,
    actions: usize,
    config: &FlatConfig,
    seed: u64,
) -> Result<Agent<FourierBasis>, LearnError> {
    let basis = FourierBasis::new(
        FourierSpec {
            order: config.order,
            kind: FourierKind::Full,
        },
        bounds,
    )?;
    let td = TdConfig::sarsa(config.alpha, config.gamma, config.lambda, config.epsilon)
        .with_traces(config.traces);
    Agent::new(basis, actions, td, seed)
}

/// Sarsa(λ) over a full Fourier basis of an environment's state variables.
#[derive(Debug, Clone)]
pub struct FlatLearner {
    agent: Agent<FourierBasis>,
    config: FlatConfig,
}

impl FlatLearner {
    /// A learner for environments with `spec`, exploring with `seed`.
    pub fn new(spec: &EnvSpec, config: FlatConfig, seed: u64) -> Result<FlatLearner, FlatError> {
        let ActionSpace::Discrete { names } = &spec.actions else {
            return Err(FlatError::NotDiscrete);
        };
        let bounds = spec.variables.iter().map(|v| (v.low, v.high)).collect();
        Ok(FlatLearner {
            agent: sarsa_agent(bounds, names.len(), &config, seed)?,
            config,
        })
    }

    /// Runs one episode on `env` (reset with `reset_seed`), learning as it goes.
    pub fn episode<E: Env + ?Sized>(
        &mut self,
        env: &mut E,
        reset_seed: Option<u64>,
    ) -> Result<EpisodeRecord, FlatError> {
        let obs = env.reset(reset_seed)?;
        let mut action = self.agent.begin(&obs.state)?;
        let (mut ret, mut steps) = (0.0, 0u64);
        loop {
            let tr = env.step(&Action::Discrete(action as u32))?;
            ret += tr.reward;
            steps += 1;
            let cut = !tr.terminal && (tr.truncated || steps >= self.config.max_steps);
            match self.agent.step(tr.reward, &tr.next_state, tr.terminal)? {
                Some(next) if !cut => action = next,
                _ => break,
            }
        }
        Ok(EpisodeRecord::new(ret, steps))
    }

    /// The learned action values as a wire policy.
    pub fn policy(&self) -> LinearPolicy {
        self.agent.to_policy()
    }

    pub fn config(&self) -> &FlatConfig {
        &self.config
    }
}
