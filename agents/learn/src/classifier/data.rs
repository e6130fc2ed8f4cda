//! Labelled states for initiation-set learning: the raw states' polynomial features (over
//! inputs scaled to `[0, 1]` by declared bounds), labels, class fractions, and the raw
//! positive examples the δ_max constraint needs.

use crate::error::{LearnError, check_finite, check_len};
use crate::poly::PolyFeatures;
use crate::scale::unit;

use super::ClassifierError;
use super::near::PointIndex;

/// A growing set of labelled states.
#[derive(Debug, Clone, PartialEq)]
pub struct LabelledSet {
    poly: PolyFeatures,
    bounds: Vec<(f64, f64)>,
    /// Row-major features, `poly.len()` per example.
    rows: Vec<f64>,
    labels: Vec<bool>,
    positives: PointIndex,
    scaled: Vec<f64>,
}

impl LabelledSet {
    /// An empty set over states with these bounds and full tensor features of `degree`.
    ///
    /// # Errors
    /// Too many features, or bad bounds.
    pub fn new(bounds: Vec<(f64, f64)>, degree: u32) -> Result<LabelledSet, LearnError> {
        let poly = PolyFeatures::new(degree, bounds.len())
            .filter(|p| p.len() <= 1 << 16)
            .ok_or(ClassifierError::TooLarge {
                degree,
                inputs: bounds.len(),
            })?;
        for (index, &(low, high)) in bounds.iter().enumerate() {
            if !(low.is_finite() && high.is_finite() && low <= high) {
                return Err(LearnError::Bounds { index, low, high });
            }
        }
        Ok(LabelledSet {
            poly,
            scaled: vec![0.0; bounds.len()],
            bounds,
            rows: Vec::new(),
            labels: Vec::new(),
            positives: PointIndex::new(),
        })
    }

    pub fn poly(&self) -> PolyFeatures {
        self.poly
    }

    pub fn bounds(&self) -> &[(f64, f64)] {
        &self.bounds
    }

    /// Number of examples.
    pub fn len(&self) -> usize {
        self.labels.len()
    }

    pub fn is_empty(&self) -> bool {
        self.labels.is_empty()
    }

    /// Number of positive examples.
    pub fn positives_count(&self) -> usize {
        self.positives.len()
    }

    /// (f₊, f₋): the fractions of positive and negative examples (0, 0 when empty).
    pub fn fractions(&self) -> (f64, f64) {
        if self.is_empty() {
            return (0.0, 0.0);
        }
        let n = self.len() as f64;
        let p = self.positives.len() as f64 / n;
        (p, 1.0 - p)
    }

    /// The raw positive states.
    pub fn positives(&self) -> &[Vec<f64>] {
        self.positives.points()
    }

    /// Features and label of example `i`.
    pub fn example(&self, i: usize) -> (&[f64], bool) {
        let f = self.poly.len();
        (&self.rows[i * f..(i + 1) * f], self.labels[i])
    }

    /// Checks a state's dimension and finiteness.
    ///
    /// # Errors
    /// Wrong dimension or non-finite.
    pub fn check(&self, state: &[f64]) -> Result<(), LearnError> {
        check_len("state", state.len(), self.bounds.len())?;
        check_finite("state", state)
    }

    /// φ(state) into `out` (`out.len()` = feature count); `state` must pass [`check`](Self::check).
    pub fn featurize_into(&mut self, state: &[f64], out: &mut [f64]) {
        for ((s, &x), &b) in self.scaled.iter_mut().zip(state).zip(&self.bounds) {
            *s = unit(x, b);
        }
        self.poly.eval_into(&self.scaled, out);
    }

    /// Adds a labelled state.
    ///
    /// # Errors
    /// Wrong dimension or non-finite.
    pub fn push(&mut self, state: &[f64], positive: bool) -> Result<(), LearnError> {
        self.check(state)?;
        let f = self.poly.len();
        let start = self.rows.len();
        self.rows.resize(start + f, 0.0);
        let mut row = std::mem::take(&mut self.rows);
        self.featurize_into(state, &mut row[start..]);
        self.rows = row;
        self.labels.push(positive);
        if positive {
            self.positives.push(state.to_vec());
        }
        Ok(())
    }

    /// Whether `state` lies within Euclidean distance `d` (raw state) of a positive example.
    pub fn near_positive(&mut self, state: &[f64], d: f64) -> bool {
        self.positives.any_within(state, d)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stores_features_fractions_and_positives() {
        let mut s = LabelledSet::new(vec![(0.0, 2.0), (0.0, 1.0)], 1).unwrap();
        s.push(&[1.0, 0.5], true).unwrap();
        s.push(&[2.0, 0.0], false).unwrap();
        s.push(&[0.0, 1.0], false).unwrap();
        // degree 1 over (x/2, y): 1, y, x, xy.
        assert_eq!(s.example(0), (&[1.0, 0.5, 0.5, 0.25][..], true));
        assert_eq!(s.example(1), (&[1.0, 0.0, 1.0, 0.0][..], false));
        let (p, n) = s.fractions();
        assert!((p - 1.0 / 3.0).abs() < 1e-15 && (n - 2.0 / 3.0).abs() < 1e-15);
        assert!(s.near_positive(&[1.05, 0.5], 0.1));
        assert!(!s.near_positive(&[1.2, 0.5], 0.1));
        assert!(s.push(&[1.0], true).is_err());
        assert!(s.push(&[f64::NAN, 0.0], true).is_err());
        assert_eq!(s.len(), 3);
    }
}
