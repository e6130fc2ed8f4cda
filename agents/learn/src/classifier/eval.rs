//! Evaluating a [`Classifier`] on a state: its decision value and whether it accepts the state.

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
    if state.len() != c.inputs() {
        return Err(ClassifierError::StateDimension {
            got: state.len(),
            expected: c.inputs(),
        });
    }
    if state.iter().any(|x| !x.is_finite()) {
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
    let scaled: Vec<f64> = state
        .iter()
        .zip(&c.bounds)
        .map(|(&x, &b)| unit(x, b))
        .collect();
    let phi = poly.eval(&scaled);
    Ok(phi.iter().zip(&c.weights).map(|(f, w)| f * w).sum())
}

/// Whether `c` accepts `state`: decision value ≥ 0 and, with `max_distance`, within that
/// Euclidean distance (raw state) of a stored positive example.
pub fn accepts(c: &Classifier, state: &[f64]) -> Result<bool, ClassifierError> {
    if score(c, state)? < 0.0 {
        return Ok(false);
    }
    Ok(match c.max_distance {
        None => true,
        Some(d) => c.positives.iter().any(|p| {
            p.len() == state.len()
                && p.iter()
                    .zip(state)
                    .map(|(a, b)| (a - b) * (a - b))
                    .sum::<f64>()
                    <= d * d
        }),
    })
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
