//! Initiation-set classifiers (seed §3.2.1, §3.3.1): evaluating the wire form
//! ([`skillbus_wire::msg::Classifier`]) on a state, and learning one from labelled states —
//! weighted logistic regression ([`LogisticClassifier`]) or a soft-margin linear SVM solved
//! with clarabel ([`SvmClassifier`]) — behind [`InitiationClassifier`].

mod data;
mod eval;
mod learner;
mod linear;
mod logistic;
mod near;
mod reservoir;
mod svm;
mod weighting;

pub use data::LabelledSet;
pub use eval::{ClassifierError, Scorer, accepts, score};
pub use learner::{ConvergenceTest, InitiationClassifier, mean_abs_change};
pub use linear::{LinearClassifier, LinearFit};
pub use logistic::{LogisticClassifier, LogisticConfig, sigmoid};
pub use near::PointIndex;
pub use reservoir::{Place, Reservoir};
pub use svm::{SvmClassifier, SvmConfig};
pub use weighting::ClassWeighting;

#[cfg(test)]
mod bounded_tests;
#[cfg(test)]
mod tests;
