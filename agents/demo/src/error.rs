//! The demonstrators' errors.

use skillbus_wire::EnvError;

/// Why a plan or a demonstration failed.
#[derive(Debug, thiserror::Error)]
pub enum DemoError {
    /// The environment refused a reset or a step.
    #[error("environment: {0}")]
    Env(#[from] EnvError),
    /// A planner or demonstrator setting is out of range.
    #[error("invalid setting: {0}")]
    Config(String),
    /// The environment's action space is not discrete.
    #[error("the planner needs a discrete action space")]
    NotDiscrete,
    /// No path through the free space joins the start to the goal.
    #[error("start {start} ({x}, {y}) has no path to the goal through the free space")]
    NoPath { start: usize, x: f64, y: f64 },
}
