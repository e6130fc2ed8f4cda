//! The `Env` trait: simulators implement it in process, and the transport crate
//! (`skillbus-bus`) implements it over the bus (`RemoteEnv`) and serves any `Env` on it.

use crate::msg::{Action, EnvSpec, Observation, Transition};

/// Why an environment call failed. In-process simulators fail only on invalid input; a remote
/// environment also fails when the simulator cannot be reached.
#[derive(Debug, thiserror::Error)]
pub enum EnvError {
    #[error("invalid action: {0}")]
    InvalidAction(String),
    #[error("step before reset: call reset first")]
    NotReset,
    #[error("step after the episode ended (episode {episode}, t = {t}): call reset")]
    EpisodeOver { episode: u64, t: u64 },
    #[error("out of sync with the simulator: {0}")]
    OutOfSync(String),
    /// The transport failed (a remote environment: timeout, no responder, bad reply).
    #[error(transparent)]
    Transport(Box<dyn std::error::Error + Send + Sync>),
}

/// A reinforcement-learning environment: a spec, a seeded reset, and a step.
///
/// Steps are deterministic given the reset seed and the actions (DESIGN.md rule 3).
pub trait Env {
    /// What the environment declares about itself.
    fn spec(&self) -> &EnvSpec;
    /// Starts a new episode. With `Some(seed)` the start state is a function of the seed alone.
    fn reset(&mut self, seed: Option<u64>) -> Result<Observation, EnvError>;
    /// Applies one action to the current episode.
    fn step(&mut self, action: &Action) -> Result<Transition, EnvError>;
}

impl<E: Env + ?Sized> Env for Box<E> {
    fn spec(&self) -> &EnvSpec {
        (**self).spec()
    }
    fn reset(&mut self, seed: Option<u64>) -> Result<Observation, EnvError> {
        (**self).reset(seed)
    }
    fn step(&mut self, action: &Action) -> Result<Transition, EnvError> {
        (**self).step(action)
    }
}
