//! Errors of the CST segmenter: bad configurations and models, mismatched inputs, and a failed
//! factorisation of a segment's statistics.

use skillbus_learn::LearnError;

/// Why a CST call was refused. Every variant names what was wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CstError {
    #[error("invalid parameter {name} = {value}: {reason}")]
    Parameter {
        name: &'static str,
        value: f64,
        reason: &'static str,
    },
    #[error("the segmenter needs at least one model")]
    NoModels,
    #[error("model {model:?}: {reason}")]
    Model { model: String, reason: String },
    #[error("model index {index} out of range: there are {models} models")]
    UnknownModel { index: usize, models: usize },
    #[error("{what} has {got} entries, expected {expected}")]
    Dimension {
        what: &'static str,
        got: usize,
        expected: usize,
    },
    #[error("{what} has a non-finite value")]
    NonFinite { what: &'static str },
    #[error(
        "Cholesky factorisation of A + δ⁻²I failed ({features} features, {points} points): the statistics are not finite or δ is too large"
    )]
    Factorisation { features: usize, points: u64 },
    #[error("segment statistics of different shapes or discounts cannot be combined ({reason})")]
    Incompatible { reason: &'static str },
    #[error("trajectory: {0}")]
    Trajectory(#[from] skillbus_wire::msg::TrajectoryError),
    #[error(transparent)]
    Learn(#[from] LearnError),
    #[error("policy fit: {0}")]
    Ridge(#[from] crate::ridge::RidgeError),
    #[error("skill of tree node {node}: {reason}")]
    Skill { node: usize, reason: String },
    #[error("{0}")]
    Request(String),
}

/// Checks that `value` is finite and strictly positive.
pub(crate) fn check_positive(name: &'static str, value: f64) -> Result<(), CstError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(CstError::Parameter {
            name,
            value,
            reason: "must be finite and > 0",
        })
    }
}
