//! Why abstraction selection refused a call: every variant names what was wrong and where.

use skillbus_learn::LearnError;
use skillbus_wire::msg::TrajectoryError;

/// Errors of the selection core.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SelectError {
    #[error("the abstraction library is empty")]
    EmptyLibrary,
    #[error("unknown abstraction {name:?} (the library has {known:?})")]
    UnknownAbstraction { name: String, known: Vec<String> },
    #[error("abstraction {name:?} appears twice in the library")]
    DuplicateAbstraction { name: String },
    #[error("abstraction {name:?} is invalid: {source}")]
    InvalidAbstraction {
        name: String,
        #[source]
        source: LearnError,
    },
    #[error("{what} has {got} entries, expected {expected}")]
    Dimension {
        what: String,
        got: usize,
        expected: usize,
    },
    #[error("{what} is not finite ({value})")]
    NonFinite { what: String, value: f64 },
    #[error("invalid parameter {name} = {value}: {reason}")]
    Parameter {
        name: &'static str,
        value: f64,
        reason: &'static str,
    },
    #[error("invalid prior: {0}")]
    Prior(String),
    #[error("invalid action: {0}")]
    Action(String),
    #[error("malformed trajectory {id:?}: {source}")]
    Trajectory {
        id: String,
        #[source]
        source: TrajectoryError,
    },
    #[error(
        "abstraction {abstraction:?}: A + {eta}·I is singular ({features} features, {samples} samples); add data or set η > 0"
    )]
    Singular {
        abstraction: String,
        features: usize,
        samples: u64,
        eta: f64,
    },
    #[error("no data to select with: {0}")]
    EmptyData(&'static str),
    /// An error another process (the selection service) reported, as its text.
    #[error("{0}")]
    Reported(String),
    #[error("cannot carry weights from {from} to {to}: {reason}")]
    Upgrade {
        from: String,
        to: String,
        reason: String,
    },
}

/// Checks that a scalar is finite; `what` names it in the error.
pub(crate) fn finite(what: impl FnOnce() -> String, value: f64) -> Result<(), SelectError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(SelectError::NonFinite {
            what: what(),
            value,
        })
    }
}

/// Checks that every entry of a slice is finite; `what` names the slice.
pub(crate) fn all_finite(what: impl Fn() -> String, xs: &[f64]) -> Result<(), SelectError> {
    match xs.iter().position(|x| !x.is_finite()) {
        None => Ok(()),
        Some(i) => Err(SelectError::NonFinite {
            what: format!("{}[{i}]", what()),
            value: xs[i],
        }),
    }
}
