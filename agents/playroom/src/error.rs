//! Errors of the Playroom agents.

use skillbus_abstraction::{SelectError, SessionError};
use skillbus_learn::LearnError;
use skillbus_wire::EnvError;

/// Why a Playroom agent could not go on.
#[derive(Debug, thiserror::Error)]
pub enum PlayroomError {
    /// The environment is not the Continuous Playroom (state size, actions or library).
    #[error("not a Continuous Playroom: {0}")]
    NotPlayroom(String),
    /// An abstraction the agent needs is missing from the environment's library.
    #[error("abstraction {name:?} is not in the environment's library")]
    MissingAbstraction { name: String },
    /// Selection options were asked for without a way to open selection sessions.
    #[error("option kind `selection` needs a selection session factory")]
    NoSessions,
    #[error("bad parameter {name} = {value}: {reason}")]
    Parameter {
        name: &'static str,
        value: f64,
        reason: &'static str,
    },
    #[error(transparent)]
    Env(#[from] EnvError),
    #[error(transparent)]
    Learn(#[from] LearnError),
    #[error(transparent)]
    Select(#[from] SelectError),
    #[error(transparent)]
    Session(#[from] SessionError),
}
