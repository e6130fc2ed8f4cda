//! Why an experiment could not run or write its results: the harness's and the figures'
//! errors, an algorithm crate's error with what was being done, or a bad setting.

use std::fmt::Display;

use skillbus_learn::run::BoxError;

use crate::HarnessError;
use crate::report::ReportError;

/// What went wrong in an experiment.
#[derive(Debug, thiserror::Error)]
pub enum ExperimentError {
    #[error(transparent)]
    Harness(#[from] HarnessError),
    #[error(transparent)]
    Report(#[from] ReportError),
    #[error(transparent)]
    Figure(#[from] skillbus_dashboards::figures::FigureError),
    #[error(transparent)]
    Learn(#[from] skillbus_learn::LearnError),
    #[error(transparent)]
    Cst(#[from] skillbus_cst::CstError),
    #[error(transparent)]
    Chaining(#[from] skillbus_chaining::ChainingError),
    #[error(transparent)]
    Selection(#[from] skillbus_abstraction::SelectError),
    #[error(transparent)]
    Playroom(#[from] skillbus_playroom::PlayroomError),
    #[error(transparent)]
    Demo(#[from] skillbus_demo::DemoError),
    /// A study's CSV could not be written (a row of the wrong length).
    #[error("writing a CSV")]
    Csv(#[from] csv::Error),
    /// A step failed: what was being done, and why.
    #[error("{context}")]
    Context {
        context: String,
        #[source]
        source: BoxError,
    },
    /// The settings cannot run (named in the message).
    #[error("{0}")]
    Invalid(String),
}

/// Adds what was being done to any error, as an [`ExperimentError::Context`].
pub trait Context<T> {
    /// # Errors
    /// The error of `self`, with `context`.
    fn context(self, context: impl Display) -> Result<T, ExperimentError>;

    /// # Errors
    /// The error of `self`, with the context `f` makes (only on error).
    fn with_context<D: Display>(self, f: impl FnOnce() -> D) -> Result<T, ExperimentError>;
}

impl<T, E: Into<BoxError>> Context<T> for Result<T, E> {
    fn context(self, context: impl Display) -> Result<T, ExperimentError> {
        self.map_err(|e| ExperimentError::Context {
            context: context.to_string(),
            source: e.into(),
        })
    }

    fn with_context<D: Display>(self, f: impl FnOnce() -> D) -> Result<T, ExperimentError> {
        self.map_err(|e| ExperimentError::Context {
            context: f().to_string(),
            source: e.into(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn context_keeps_the_cause() {
        let r: Result<(), std::io::Error> = Err(std::io::Error::other("disk full"));
        let e = r.context("writing summary.csv").unwrap_err();
        assert_eq!(e.to_string(), "writing summary.csv");
        let source = std::error::Error::source(&e).map(ToString::to_string);
        assert_eq!(source.as_deref(), Some("disk full"));
    }
}
