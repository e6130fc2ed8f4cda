//! Initiation-set classifiers (seed §3.3.1). This module evaluates the wire form
//! ([`skillbus_bus::msg::Classifier`]) on a state; learning them lives beside it.

mod eval;

pub use eval::{ClassifierError, accepts, score};
