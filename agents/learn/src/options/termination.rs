//! Termination conditions of subgoal options (seed §3.2.1: β_o = T, the target event): the
//! task's end-of-episode event, a region given by a classifier (e.g. another option's
//! initiation set), or any predicate.

use std::fmt;

use skillbus_wire::msg::Classifier;

use crate::classifier::accepts;
use crate::error::LearnError;

/// The target event T of a subgoal option; the option terminates (successfully) when it fires.
pub trait Termination: fmt::Debug + Send {
    /// T(s') for a step that ended in `state`, `terminal` if the task's episode ended there.
    ///
    /// # Errors
    /// A state the condition cannot evaluate.
    fn triggered(&self, state: &[f64], terminal: bool) -> Result<bool, LearnError>;
}

/// T₀ of the seed: the task's terminal states (e.g. the Pinball goal).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct EpisodeEnd;

impl Termination for EpisodeEnd {
    fn triggered(&self, _state: &[f64], terminal: bool) -> Result<bool, LearnError> {
        Ok(terminal)
    }
}

/// T(s) = 1 inside a region given by a classifier in wire form (e.g. a snapshot of the next
/// option's initiation set, seed §3.2.2).
#[derive(Debug, Clone, PartialEq)]
pub struct InRegion(pub Classifier);

impl Termination for InRegion {
    fn triggered(&self, state: &[f64], _terminal: bool) -> Result<bool, LearnError> {
        Ok(accepts(&self.0, state)?)
    }
}

/// Any predicate `f(state, terminal)`.
pub struct FnTermination<F>(pub F);

impl<F> fmt::Debug for FnTermination<F> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("FnTermination(..)")
    }
}

impl<F: Fn(&[f64], bool) -> bool + Send> Termination for FnTermination<F> {
    fn triggered(&self, state: &[f64], terminal: bool) -> Result<bool, LearnError> {
        Ok((self.0)(state, terminal))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use skillbus_wire::msg::ClassifierKind;

    #[test]
    fn conditions() {
        assert!(EpisodeEnd.triggered(&[0.0], true).unwrap());
        assert!(!EpisodeEnd.triggered(&[0.0], false).unwrap());
        // x ≥ 0.5 on [0, 1]: weights over (1, x) = (-0.5, 1).
        let c = Classifier {
            kind: ClassifierKind::Logistic,
            degree: 1,
            bounds: vec![(0.0, 1.0)],
            weights: vec![-0.5, 1.0],
            max_distance: None,
            positives: vec![],
        };
        let t = InRegion(c);
        assert!(t.triggered(&[0.7], false).unwrap());
        assert!(!t.triggered(&[0.2], true).unwrap());
        assert!(t.triggered(&[0.2, 0.1], false).is_err());
        let f = FnTermination(|s: &[f64], _| s[0] > 1.0);
        assert!(f.triggered(&[2.0], false).unwrap());
    }
}
