//! The initiation-set classifier trait (seed §3.2.1, §3.3.1), the weight-change measure and
//! the convergence test "weights changed on average less than ε_I per episode for two
//! consecutive episodes".

use std::fmt::Debug;

use skillbus_wire::msg::Classifier;

use crate::error::LearnError;

/// A classifier learned from labelled states that decides an option's initiation set.
pub trait InitiationClassifier: Debug + Send {
    /// Adds one labelled state and retrains.
    ///
    /// # Errors
    /// A bad state (dimension, non-finite) or a failed solve.
    fn add_example(&mut self, state: &[f64], positive: bool) -> Result<(), LearnError>;

    /// Adds several labelled states and retrains once (see each implementation for how this
    /// relates to adding them one at a time).
    ///
    /// # Errors
    /// As [`add_example`](Self::add_example); the examples before the bad one are kept.
    fn add_examples(&mut self, examples: &[(Vec<f64>, bool)]) -> Result<(), LearnError>;

    /// Whether `state` is in the initiation set (true everywhere before the first positive example).
    ///
    /// # Errors
    /// A bad state.
    fn predict(&mut self, state: &[f64]) -> Result<bool, LearnError>;

    /// The decision value w·φ(state) (+∞ before the first positive example), ignoring δ_max.
    ///
    /// # Errors
    /// A bad state.
    fn score(&mut self, state: &[f64]) -> Result<f64, LearnError>;

    /// Number of examples added in all (held or not).
    fn examples(&self) -> usize;

    /// The current weights (empty before the first positive example).
    fn weights(&self) -> &[f64];

    /// The wire form (`ClassifierKind::Always` before the first positive example).
    fn to_msg(&self) -> Classifier;

    /// From now on fits each new batch of examples over the batch and a class-balanced uniform
    /// sample of at most `per_class` older examples of each class, holding only those rows
    /// ([`LabelledSet::bound`](super::LabelledSet::bound)); the raw positives of the δ_max
    /// restriction are all kept. `None` (the default): over all the examples (the seed's rule).
    fn bound_training(&mut self, per_class: Option<usize>);

    /// Whether `state` lies within Euclidean distance `d` (raw state) of a negative example.
    fn near_negative(&mut self, state: &[f64], d: f64) -> bool;

    /// Whether `state` lies within Euclidean distance `d` (raw state) of a positive example
    /// that the δ_max restriction uses.
    fn near_positive(&mut self, state: &[f64], d: f64) -> bool;

    /// Removes the positives within `d` of `state` from the δ_max restriction (they stay
    /// training examples), so that `state` leaves a set restricted to `d`; returns how many.
    fn forget_positives_near(&mut self, state: &[f64], d: f64) -> usize;

    /// Restricts the set to within this Euclidean distance (raw state) of a positive example
    /// (seed δ_max), or lifts the restriction.
    fn set_max_distance(&mut self, d: Option<f64>);

    /// Records the current weights as the reference for [`weight_change`](Self::weight_change)
    /// (call at the end of each episode).
    fn mark(&mut self);

    /// Mean |w_i − w_i(mark)| over the weights: the seed's "weights changed on average".
    /// Weights absent at the mark (before any data) count from 0.
    fn weight_change(&self) -> f64;
}

/// Mean absolute difference, treating missing entries of `reference` as 0.
pub fn mean_abs_change(current: &[f64], reference: &[f64]) -> f64 {
    if current.is_empty() {
        return 0.0;
    }
    let sum: f64 = current
        .iter()
        .enumerate()
        .map(|(i, w)| (w - reference.get(i).copied().unwrap_or(0.0)).abs())
        .sum();
    sum / current.len() as f64
}

/// The seed's convergence test (§3.3.1): converged once the per-episode weight change stays
/// below `threshold` (ε_I = 0.15) for `required` (2) consecutive episodes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConvergenceTest {
    pub threshold: f64,
    pub required: u32,
    streak: u32,
}

impl ConvergenceTest {
    pub fn new(threshold: f64, required: u32) -> ConvergenceTest {
        ConvergenceTest {
            threshold,
            required,
            streak: 0,
        }
    }

    /// ε_I = 0.15, two consecutive episodes.
    pub fn seed() -> ConvergenceTest {
        ConvergenceTest::new(0.15, 2)
    }

    /// Records one episode's weight change; returns whether the test has now passed.
    pub fn record(&mut self, change: f64) -> bool {
        if change < self.threshold {
            self.streak += 1;
        } else {
            self.streak = 0;
        }
        self.converged()
    }

    pub fn converged(&self) -> bool {
        self.streak >= self.required
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn change_and_convergence_by_hand() {
        assert_eq!(mean_abs_change(&[1.0, -1.0, 0.5], &[0.5, 0.0, 0.5]), 0.5);
        assert_eq!(mean_abs_change(&[2.0, 2.0], &[]), 2.0);
        let mut t = ConvergenceTest::seed();
        assert!(!t.record(0.1));
        assert!(!t.record(0.2));
        assert!(!t.record(0.14));
        assert!(t.record(0.0));
        assert!(t.converged());
    }
}
