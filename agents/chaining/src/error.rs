//! Errors of the skill-chaining agent.

use skillbus_learn::LearnError;
use skillbus_wire::EnvError;

/// Why skill chaining could not go on.
#[derive(Debug, thiserror::Error)]
pub enum ChainingError {
    #[error("{path}:{line}:{column}: {message}")]
    Config {
        path: String,
        line: usize,
        column: usize,
        message: String,
    },
    #[error("skill chaining needs a discrete action space")]
    NotDiscrete,
    #[error("bad parameter: {0}")]
    Parameter(String),
    #[error(transparent)]
    Env(#[from] EnvError),
    #[error(transparent)]
    Learn(#[from] LearnError),
}
