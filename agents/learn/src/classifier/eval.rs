//! Evaluating a [`Classifier`] on a state: its decision value and whether it accepts the state;
//! [`Scorer`] for many classifiers on one state.

use skillbus_wire::msg::{Classifier, ClassifierKind};

use crate::poly::PolyFeatures;
use crate::scale::unit;

/// Why a classifier cannot be evaluated on a state.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ClassifierError {
    #[error("state has {got} variables, the classifier takes {expected}")]
    StateDimension { got: usize, expected: usize },
    #[error("classifier has {got} weights, degree {degree} over {inputs} inputs needs {expected}")]
    WeightCount {
        got: usize,
        expected: usize,
        degree: u32,
        inputs: usize,
    },
    #[error("classifier of degree {degree} over {inputs} inputs is too large")]
    TooLarge { degree: u32, inputs: usize },
    #[error("state has a non-finite value")]
    NonFinite,
}

/// The decision value `w · φ(x)` (`+∞` for `Always`), ignoring `max_distance`.
pub fn score(c: &Classifier, state: &[f64]) -> Result<f64, ClassifierError> {
    Scorer::new(state).score(c)
}

/// Whether `c` accepts `state`: decision value ≥ 0 and, with `max_distance`, within that
/// Euclidean distance (raw state) of a stored positive example.
pub fn accepts(c: &Classifier, state: &[f64]) -> Result<bool, ClassifierError> {
    Ok(Scorer::new(state).judge(c)?.0)
}

/// Evaluates many classifiers on one state: the polynomial features of the state are
/// computed once per degree and bounds and shared by every classifier with the same ones (the
/// skills of one environment usually all have them), so each further classifier costs a dot
/// product. The values are those of [`score`] to the bit: the same features, the same sum.
#[derive(Debug, Clone)]
pub struct Scorer<'s> {
    state: &'s [f64],
    finite: bool,
    /// The sets of features computed so far.
    cache: Vec<Features>,
}

/// The state's features for one degree and one set of bounds.
#[derive(Debug, Clone)]
struct Features {
    degree: u32,
    bounds: Vec<(f64, f64)>,
    phi: Vec<f64>,
}

impl<'s> Scorer<'s> {
    pub fn new(state: &'s [f64]) -> Scorer<'s> {
        Scorer {
            state,
            finite: state.iter().all(|x| x.is_finite()),
            cache: Vec::new(),
        }
    }

    /// The decision value of `c` at the state (see [`score`]).
    ///
    /// # Errors
    /// The state does not fit the classifier, or is not finite.
    pub fn score(&mut self, c: &Classifier) -> Result<f64, ClassifierError> {
        let state = self.state;
        if state.len() != c.inputs() {
            return Err(ClassifierError::StateDimension {
                got: state.len(),
                expected: c.inputs(),
            });
        }
        if !self.finite {
            return Err(ClassifierError::NonFinite);
        }
        if c.kind == ClassifierKind::Always {
            return Ok(f64::INFINITY);
        }
        let poly = PolyFeatures::new(c.degree, c.inputs()).ok_or(ClassifierError::TooLarge {
            degree: c.degree,
            inputs: c.inputs(),
        })?;
        if c.weights.len() != poly.len() {
            return Err(ClassifierError::WeightCount {
                got: c.weights.len(),
                expected: poly.len(),
                degree: c.degree,
                inputs: c.inputs(),
            });
        }
        let phi = self.features(c.degree, &c.bounds, poly);
        Ok(phi.iter().zip(&c.weights).map(|(f, w)| f * w).sum())
    }

    /// The state's features for `degree` and `bounds` (scaled by them, then
    /// [`PolyFeatures`]), computed once and kept. `state.len()` must equal `bounds.len()`.
    pub fn features_for(&mut self, degree: u32, bounds: &[(f64, f64)]) -> Option<&[f64]> {
        if self.state.len() != bounds.len() || !self.finite {
            return None;
        }
        let poly = PolyFeatures::new(degree, bounds.len())?;
        Some(self.features(degree, bounds, poly))
    }

    fn features(&mut self, degree: u32, bounds: &[(f64, f64)], poly: PolyFeatures) -> &[f64] {
        let state = self.state;
        let at = match self
            .cache
            .iter()
            .position(|f| f.degree == degree && f.bounds == bounds)
        {
            Some(at) => at,
            None => {
                let scaled: Vec<f64> = state
                    .iter()
                    .zip(bounds)
                    .map(|(&x, &b)| unit(x, b))
                    .collect();
                self.cache.push(Features {
                    degree,
                    bounds: bounds.to_vec(),
                    phi: poly.eval(&scaled),
                });
                self.cache.len() - 1
            }
        };
        &self.cache[at].phi
    }

    /// Whether `c` accepts the state (see [`accepts`]), and its decision value.
    ///
    /// # Errors
    /// As [`Scorer::score`].
    pub fn judge(&mut self, c: &Classifier) -> Result<(bool, f64), ClassifierError> {
        let s = self.score(c)?;
        if s < 0.0 {
            return Ok((false, s));
        }
        let state = self.state;
        let near = match c.max_distance {
            None => true,
            Some(d) => c.positives.iter().any(|p| {
                p.len() == state.len()
                    && p.iter()
                        .zip(state)
                        .map(|(a, b)| (a - b) * (a - b))
                        .sum::<f64>()
                        <= d * d
            }),
        };
        Ok((near, s))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn disc() -> Classifier {
        // Accepts (x-0.5)² + (y-0.5)² ≤ 0.04 over the unit square: 0.04 - 0.5 + x - x² + y - y².
        // Features (degree 2, last fastest): 1, y, y², x, xy, xy², x², x²y, x²y².
        Classifier {
            kind: ClassifierKind::Logistic,
            degree: 2,
            bounds: vec![(0.0, 1.0), (0.0, 1.0)],
            weights: vec![0.04 - 0.5, 1.0, -1.0, 1.0, 0.0, 0.0, -1.0, 0.0, 0.0],
            max_distance: None,
            positives: vec![],
        }
    }

    #[test]
    fn a_scorer_gives_scores_to_the_bit_over_mixed_bounds_and_degrees() {
        let mut seed = 7u64;
        let mut next = move || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let state = [0.31, -0.7, 0.05];
        let mut scorer = Scorer::new(&state);
        let mut checked = 0;
        for k in 0..60 {
            let degree = 1 + k % 3;
            let bounds: Vec<(f64, f64)> = (0..3)
                .map(|i| {
                    (
                        -1.0 - f64::from(k % 2) * f64::from(i),
                        1.0 + f64::from(k % 4),
                    )
                })
                .collect();
            let n = (degree as usize + 1).pow(3);
            let c = Classifier {
                kind: ClassifierKind::Logistic,
                degree,
                bounds,
                weights: (0..n).map(|_| next() * 2.0 - 1.0).collect(),
                max_distance: (k % 5 == 0).then_some(0.5),
                positives: vec![vec![0.3, -0.6, 0.0]],
            };
            let got = scorer.judge(&c).unwrap();
            assert_eq!(got.1.to_bits(), score(&c, &state).unwrap().to_bits());
            assert_eq!(got.0, accepts(&c, &state).unwrap());
            checked += 1;
        }
        assert_eq!(checked, 60);
        // Three degrees by four bound sets at most: the features were shared.
        assert!(scorer.cache.len() <= 12, "{}", scorer.cache.len());
        // Shape errors are the same as `score`'s.
        let bad = Classifier::always(vec![(0.0, 1.0); 2]);
        assert_eq!(scorer.score(&bad), score(&bad, &state));
    }

    #[test]
    fn decision_value_by_hand() {
        let c = disc();
        assert!((score(&c, &[0.5, 0.5]).unwrap() - 0.04).abs() < 1e-15);
        assert!(accepts(&c, &[0.6, 0.5]).unwrap());
        assert!(!accepts(&c, &[0.9, 0.9]).unwrap());
    }

    #[test]
    fn max_distance_restricts_to_positives() {
        let mut c = disc();
        c.max_distance = Some(0.05);
        c.positives = vec![vec![0.5, 0.5]];
        assert!(accepts(&c, &[0.52, 0.5]).unwrap());
        assert!(
            !accepts(&c, &[0.6, 0.5]).unwrap(),
            "inside the disc but too far from a positive"
        );
    }

    #[test]
    fn always_and_shape_errors() {
        let a = Classifier::always(vec![(0.0, 1.0); 3]);
        assert!(accepts(&a, &[0.1, 5.0, -2.0]).unwrap());
        assert_eq!(
            score(&a, &[0.1]),
            Err(ClassifierError::StateDimension {
                got: 1,
                expected: 3
            })
        );
        let mut c = disc();
        c.weights.pop();
        assert!(matches!(
            score(&c, &[0.1, 0.1]),
            Err(ClassifierError::WeightCount { expected: 9, .. })
        ));
        assert_eq!(
            score(&disc(), &[f64::NAN, 0.0]),
            Err(ClassifierError::NonFinite)
        );
    }
}
