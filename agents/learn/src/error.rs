//! Errors of the learning core: bad configurations, mismatched shapes, non-finite data.

use skillbus_wire::msg::FourierKind;

use crate::classifier::ClassifierError;

/// Why a learning-core call was refused. Every variant names what was wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LearnError {
    #[error("invalid parameter {name} = {value}: {reason}")]
    Parameter {
        name: &'static str,
        value: f64,
        reason: &'static str,
    },
    #[error("{what} has {got} entries, expected {expected}")]
    Dimension {
        what: &'static str,
        got: usize,
        expected: usize,
    },
    #[error("{what} has a non-finite value")]
    NonFinite { what: &'static str },
    #[error(
        "{kind:?} Fourier basis of order {order} over {inputs} inputs is too large (limit {limit} features)"
    )]
    BasisTooLarge {
        order: u32,
        kind: FourierKind,
        inputs: usize,
        limit: usize,
    },
    #[error("{kind:?} Fourier basis of order {order} over {inputs} inputs has no features")]
    EmptyBasis {
        order: u32,
        kind: FourierKind,
        inputs: usize,
    },
    #[error("bounds of input {index} must be finite with low <= high, got ({low}, {high})")]
    Bounds { index: usize, low: f64, high: f64 },
    #[error("abstraction {name:?}: {reason}")]
    Abstraction { name: String, reason: String },
    #[error("action {action} out of range: there are {actions} actions")]
    ActionOutOfRange { action: usize, actions: usize },
    #[error("the action mask allows no action in this state")]
    NoActionAvailable,
    #[error("step before begin: call begin at the start of each episode")]
    NotStarted,
    #[error("option slot {slot} does not exist ({slots} options)")]
    UnknownOption { slot: usize, slots: usize },
    #[error("option slot {slot} is already in the action set")]
    AlreadyAdmitted { slot: usize },
    #[error("policy has {got} weights for action {action}, the basis has {expected} features")]
    PolicyShape {
        action: usize,
        got: usize,
        expected: usize,
    },
    #[error("policy basis {got:?} differs from the agent's {expected:?}")]
    PolicyBasis {
        got: skillbus_wire::msg::FourierSpec,
        expected: skillbus_wire::msg::FourierSpec,
    },
    #[error("QP solver failed: {status}")]
    Solver { status: String },
    #[error("initiation classifier: {0}")]
    Classifier(#[from] ClassifierError),
}

/// Checks that `value` is finite and inside `[low, high]`.
pub(crate) fn check_range(
    name: &'static str,
    value: f64,
    low: f64,
    high: f64,
) -> Result<(), LearnError> {
    if value.is_finite() && (low..=high).contains(&value) {
        Ok(())
    } else {
        Err(LearnError::Parameter {
            name,
            value,
            reason: if value.is_finite() {
                "out of range"
            } else {
                "not finite"
            },
        })
    }
}

/// Checks that `value` is finite and > 0 (a learning rate, a penalty).
pub(crate) fn check_positive(name: &'static str, value: f64) -> Result<(), LearnError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(LearnError::Parameter {
            name,
            value,
            reason: "must be finite and > 0",
        })
    }
}

/// Checks a slice length.
pub(crate) fn check_len(what: &'static str, got: usize, expected: usize) -> Result<(), LearnError> {
    if got == expected {
        Ok(())
    } else {
        Err(LearnError::Dimension {
            what,
            got,
            expected,
        })
    }
}

/// Checks that every value of a slice is finite.
pub(crate) fn check_finite(what: &'static str, xs: &[f64]) -> Result<(), LearnError> {
    if xs.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(LearnError::NonFinite { what })
    }
}
