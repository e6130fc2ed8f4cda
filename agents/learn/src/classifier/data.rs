//! Labelled states for initiation-set learning: the raw states' polynomial features (over
//! inputs scaled to `[0, 1]` by declared bounds), labels, class fractions, and the raw
//! positive examples the δ_max constraint needs. Optionally [bounded](LabelledSet::bound): the
//! rows held are then a class-balanced [`Reservoir`] of the older examples plus the batch added
//! since the last [`settle`](LabelledSet::settle), while every raw positive is kept.

use crate::error::{LearnError, check_finite, check_len};
use crate::poly::PolyFeatures;
use crate::scale::unit;

use super::ClassifierError;
use super::near::PointIndex;
use super::reservoir::{Place, Reservoir};

/// A growing set of labelled states.
#[derive(Debug, Clone, PartialEq)]
pub struct LabelledSet {
    poly: PolyFeatures,
    bounds: Vec<(f64, f64)>,
    /// Row-major features of the examples held, `poly.len()` per example.
    rows: Vec<f64>,
    labels: Vec<bool>,
    /// Positive rows held.
    held_positives: usize,
    /// Examples added in all.
    seen: usize,
    /// Positive examples added in all.
    positives_seen: usize,
    /// The raw positive states (less any [forgotten](Self::forget_positives_within)).
    positives: PointIndex,
    /// The raw negative states.
    negatives: PointIndex,
    scaled: Vec<f64>,
    /// With a bound: the reservoir of rows `..settled`; rows `settled..` are the new batch.
    reservoir: Option<Reservoir>,
    settled: usize,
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
            held_positives: 0,
            seen: 0,
            positives_seen: 0,
            positives: PointIndex::new(),
            negatives: PointIndex::new(),
            reservoir: None,
            settled: 0,
        })
    }

    pub fn poly(&self) -> PolyFeatures {
        self.poly
    }

    pub fn bounds(&self) -> &[(f64, f64)] {
        &self.bounds
    }

    /// Number of examples held (all of them unless [bounded](Self::bound)): the rows a fit uses.
    pub fn len(&self) -> usize {
        self.labels.len()
    }

    pub fn is_empty(&self) -> bool {
        self.labels.is_empty()
    }

    /// Number of examples added in all (held or not).
    pub fn seen(&self) -> usize {
        self.seen
    }

    /// Number of positive examples added in all (each is kept as a raw state unless
    /// [forgotten](Self::forget_positives_within)).
    pub fn positives_count(&self) -> usize {
        self.positives_seen
    }

    /// (f₊, f₋): the fractions of positive and negative examples among those held (0, 0 when
    /// empty).
    pub fn fractions(&self) -> (f64, f64) {
        if self.is_empty() {
            return (0.0, 0.0);
        }
        let n = self.len() as f64;
        let p = self.held_positives as f64 / n;
        (p, 1.0 - p)
    }

    /// From now on hold at most `per_class` older examples of each class (a uniform sample of
    /// each class's history, [`Reservoir`]) besides the batch not yet settled; `None` holds
    /// everything again from now on. The rows held now are reduced to the sample at once.
    /// Setting the bound it already has changes nothing.
    pub fn bound(&mut self, per_class: Option<usize>) {
        if self.reservoir.as_ref().map(Reservoir::per_class) == per_class {
            return;
        }
        self.reservoir = per_class.map(Reservoir::new);
        self.settled = 0;
        self.settle();
    }

    /// The bound per class, if any.
    pub fn bound_per_class(&self) -> Option<usize> {
        self.reservoir.as_ref().map(Reservoir::per_class)
    }

    /// Offers the batch added since the last call to the reservoir (call after fitting on it):
    /// each of its rows is kept, replaces a held row of its class, or is dropped. Without a
    /// bound, nothing happens.
    pub fn settle(&mut self) {
        let Some(reservoir) = self.reservoir.as_mut() else {
            self.settled = self.labels.len();
            return;
        };
        let f = self.poly.len();
        let mut write = self.settled;
        for i in self.settled..self.labels.len() {
            let y = self.labels[i];
            // Rows in write..i are already placed or dropped: `target` ≤ i never loses one.
            let target = match reservoir.offer(y, write) {
                Place::Append => {
                    write += 1;
                    write - 1
                }
                Place::Replace(row) => row,
                Place::Drop => continue,
            };
            if target != i {
                self.rows.copy_within(i * f..(i + 1) * f, target * f);
                self.labels[target] = y;
            }
        }
        self.rows.truncate(write * f);
        self.labels.truncate(write);
        self.held_positives = self.labels.iter().filter(|&&y| y).count();
        self.settled = write;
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
        self.seen += 1;
        if positive {
            self.held_positives += 1;
            self.positives_seen += 1;
            self.positives.push(state.to_vec());
        } else {
            self.negatives.push(state.to_vec());
        }
        Ok(())
    }

    /// Whether `state` lies within Euclidean distance `d` (raw state) of a negative example.
    pub fn near_negative(&mut self, state: &[f64], d: f64) -> bool {
        self.negatives.any_within(state, d)
    }

    /// Removes the raw positive states within `d` of `state` from those the δ_max restriction
    /// uses (their feature rows stay training examples); returns how many.
    pub fn forget_positives_within(&mut self, state: &[f64], d: f64) -> usize {
        self.positives.remove_within(state, d)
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

    #[test]
    fn a_bound_holds_a_class_balanced_sample_and_every_positive() {
        // Positives at x < 0.5, negatives at x ≥ 0.5: every held row must still carry its
        // own label (rows are moved, never mixed up).
        let mut s = LabelledSet::new(vec![(0.0, 1.0), (0.0, 1.0)], 1).unwrap();
        let point = |i: usize, y: bool| {
            let x = i as f64 / 4000.0;
            [if y { x } else { 0.5 + x }, 0.5]
        };
        for i in 0..1000 {
            s.push(&point(i, true), true).unwrap();
        }
        for i in 0..100 {
            s.push(&point(i, false), false).unwrap();
        }
        let consistent = |s: &LabelledSet| {
            (0..s.len()).all(|i| {
                let (phi, y) = s.example(i);
                (phi[2] < 0.5) == y
            })
        };
        assert_eq!((s.len(), s.fractions().0), (1100, 1000.0 / 1100.0));
        s.bound(Some(50));
        assert_eq!((s.len(), s.seen(), s.positives_count()), (100, 1100, 1000));
        assert_eq!(s.fractions(), (0.5, 0.5));
        assert!(consistent(&s));
        // Older positives are sampled from the whole history, not only the latest.
        assert!((0..s.len()).any(|i| s.example(i).1 && s.example(i).0[2] < 0.05));
        // A new batch is held until settled, then sampled in; memory stays bounded.
        for round in 0..20 {
            for i in 0..30 {
                s.push(&point(1000 + 30 * round + i, true), true).unwrap();
            }
            s.push(&point(100 + round, false), false).unwrap();
            assert_eq!(s.len(), 131);
            s.settle();
            assert_eq!(s.len(), 100);
            assert!(consistent(&s));
        }
        assert_eq!((s.seen(), s.positives_count()), (1720, 1600));
        // Every raw positive is kept for δ_max.
        assert!(s.near_positive(&point(3, true), 1e-9));
        assert!(s.near_positive(&point(1599, true), 1e-9));
        // The same bound again changes nothing; lifting it holds everything from then on.
        s.bound(Some(50));
        assert_eq!(s.len(), 100);
        s.bound(None);
        s.push(&point(0, false), false).unwrap();
        s.settle();
        assert_eq!(s.len(), 101);
    }
}
