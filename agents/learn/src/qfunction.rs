//! Linear action-value functions (seed eq. 2.2 per action): one weight vector per action over a
//! shared basis, Q(s, a) = w_a · φ(s), stored action-major in one contiguous buffer.

use skillbus_wire::msg::{FourierSpec, LinearPolicy};

use crate::error::{LearnError, check_len};
use crate::kernels::dot;

/// Weights of Q over `features` basis functions for `actions` actions.
#[derive(Debug, Clone, PartialEq)]
pub struct QFunction {
    features: usize,
    actions: usize,
    /// `weights[a * features + i]`.
    weights: Vec<f64>,
}

impl QFunction {
    /// All weights zero.
    pub fn new(features: usize, actions: usize) -> QFunction {
        QFunction {
            features,
            actions,
            weights: vec![0.0; features * actions],
        }
    }

    pub fn features(&self) -> usize {
        self.features
    }

    pub fn actions(&self) -> usize {
        self.actions
    }

    /// Q(s, a) for φ(s).
    #[inline]
    pub fn value(&self, action: usize, phi: &[f64]) -> f64 {
        dot(self.weights(action), phi)
    }

    /// Q(s, ·) for every action into `out` (`out.len() == actions()`).
    #[inline]
    pub fn values_into(&self, phi: &[f64], out: &mut [f64]) {
        values_into(&self.weights, self.features, phi, out, None);
    }

    /// Q(s, ·) as a new vector.
    pub fn values(&self, phi: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; self.actions];
        self.values_into(phi, &mut out);
        out
    }

    /// w_a. Panics if `action >= actions()`.
    #[inline]
    pub fn weights(&self, action: usize) -> &[f64] {
        &self.weights[action * self.features..(action + 1) * self.features]
    }

    /// w_a, mutable. Panics if `action >= actions()`.
    #[inline]
    pub fn weights_mut(&mut self, action: usize) -> &mut [f64] {
        &mut self.weights[action * self.features..(action + 1) * self.features]
    }

    /// Every weight, action-major.
    pub fn as_slice(&self) -> &[f64] {
        &self.weights
    }

    /// Every weight, action-major, mutable.
    pub fn as_mut_slice(&mut self) -> &mut [f64] {
        &mut self.weights
    }

    /// Appends an action with weights `w`; returns its index.
    ///
    /// # Errors
    /// `w.len() != features()`.
    pub fn push_action(&mut self, w: &[f64]) -> Result<usize, LearnError> {
        check_len("new action weights", w.len(), self.features)?;
        self.weights.extend_from_slice(w);
        self.actions += 1;
        Ok(self.actions - 1)
    }

    /// The wire form, tagged with the Fourier basis the weights are over.
    pub fn to_policy(&self, fourier: FourierSpec) -> LinearPolicy {
        LinearPolicy {
            fourier,
            weights: self
                .weights
                .chunks_exact(self.features.max(1))
                .map(<[f64]>::to_vec)
                .collect(),
        }
    }

    /// Weights from the wire form, which must have `features` weights per action.
    ///
    /// # Errors
    /// A weight vector of the wrong length.
    pub fn from_policy(policy: &LinearPolicy, features: usize) -> Result<QFunction, LearnError> {
        let mut q = QFunction::new(features, 0);
        for (action, w) in policy.weights.iter().enumerate() {
            if w.len() != features {
                return Err(LearnError::PolicyShape {
                    action,
                    got: w.len(),
                    expected: features,
                });
            }
            q.push_action(w)?;
        }
        Ok(q)
    }
}

/// `out[a] = w_a · φ` for the actions with `mask[a]` (−∞ for the others), four actions at a
/// time so φ is read once per group.
#[inline]
pub(crate) fn values_into(
    weights: &[f64],
    features: usize,
    phi: &[f64],
    out: &mut [f64],
    mask: Option<&[bool]>,
) {
    let on = |a: usize| mask.is_none_or(|m| m.get(a).copied().unwrap_or(false));
    let phi = &phi[..features];
    let mut a = 0;
    let actions = out.len().min(weights.len() / features.max(1));
    while a < actions {
        if a + 4 <= actions && (a..a + 4).all(on) {
            let w = |k: usize| &weights[(a + k) * features..(a + k + 1) * features];
            let v = crate::kernels::dot4([w(0), w(1), w(2), w(3)], phi);
            out[a..a + 4].copy_from_slice(&v);
            a += 4;
        } else {
            out[a] = if on(a) {
                dot(&weights[a * features..(a + 1) * features], phi)
            } else {
                f64::NEG_INFINITY
            };
            a += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use skillbus_wire::msg::FourierKind;

    #[test]
    fn values_and_policy_round_trip() {
        let mut q = QFunction::new(3, 2);
        q.weights_mut(0).copy_from_slice(&[1.0, 2.0, 3.0]);
        q.weights_mut(1).copy_from_slice(&[-1.0, 0.0, 1.0]);
        let phi = [1.0, 0.5, -1.0];
        assert_eq!(q.values(&phi), vec![-1.0, -2.0]);
        assert_eq!(q.push_action(&[0.0, 0.0, 7.0]).unwrap(), 2);
        assert_eq!(q.value(2, &phi), -7.0);
        let spec = FourierSpec {
            order: 1,
            kind: FourierKind::Full,
        };
        let p = q.to_policy(spec);
        assert_eq!(p.weights.len(), 3);
        assert_eq!(QFunction::from_policy(&p, 3).unwrap(), q);
        assert!(matches!(
            QFunction::from_policy(&p, 4),
            Err(LearnError::PolicyShape {
                action: 0,
                got: 3,
                expected: 4
            })
        ));
    }

    #[test]
    fn grouped_values_match_single_dots_under_masks() {
        let (f, n) = (7, 6);
        let mut q = QFunction::new(f, n);
        for (i, w) in q.as_mut_slice().iter_mut().enumerate() {
            *w = (i as f64 * 0.37).sin();
        }
        let phi: Vec<f64> = (0..f).map(|i| (i as f64).cos()).collect();
        for mask in [
            None,
            Some(vec![true, true, false, true, true, true]),
            Some(vec![false; 6]),
        ] {
            let mut out = vec![0.0; n];
            values_into(q.as_slice(), f, &phi, &mut out, mask.as_deref());
            for a in 0..n {
                let on = mask.as_ref().is_none_or(|m| m[a]);
                let want = if on {
                    q.value(a, &phi)
                } else {
                    f64::NEG_INFINITY
                };
                assert!(
                    (out[a] - want).abs() < 1e-14 || out[a] == want,
                    "action {a}"
                );
            }
        }
    }
}
