//! The chosen abstraction's fitted w as an initial value function a learner can load.
//!
//! Fig. 4.2 regresses Monte Carlo returns on φ_i(σ_i(s)), so w is a *state*-value function
//! V(s) = w·φ(σ(s)) over the selection basis (seed §4.1.1: "the resulting w vector can still be
//! used as an initial value function parameter"). An option learns Q over τ's actions; with no
//! action information in the fit, the natural initial Q is Q(s, a) = V(s) for every allowed
//! action, which [`InitialValue::to_policy`] builds: one copy of w per action of τ, in τ's
//! local order. The greedy policy then starts tied everywhere (ties broken by the learner),
//! and the values — what the option's bootstrapped updates rely on — start where the samples
//! put them.
//!
//! Selection may use a lower order than learning (seed §4.1.2, §4.3: 2nd-order for selection).
//! A Fourier function of order n is also one of any order N ≥ n of the same inputs, so
//! [`InitialValue::upgrade`] carries w over exactly: each weight moves to the feature with the
//! same coefficient vector c in the target basis.

use skillbus_learn::FourierBasis;
use skillbus_wire::msg::{FourierKind, FourierSpec, LinearPolicy};

use crate::error::SelectError;

/// V(s) = w·φ(σ(s)) over a Fourier basis of an abstraction's features.
#[derive(Debug, Clone, PartialEq)]
pub struct InitialValue {
    /// Name of the abstraction σ the basis reads.
    pub abstraction: String,
    /// The basis w is over.
    pub fourier: FourierSpec,
    /// Number of abstract features (the basis inputs).
    pub inputs: usize,
    /// One weight per basis function, in the basis's enumeration order.
    pub weights: Vec<f64>,
}

impl InitialValue {
    /// Q(s, a) = V(s) for each of `actions` actions (τ's local actions).
    pub fn to_policy(&self, actions: usize) -> LinearPolicy {
        LinearPolicy {
            fourier: self.fourier,
            weights: vec![self.weights.clone(); actions],
        }
    }

    /// The same function over the basis `to` (same inputs), for learning at a higher order.
    ///
    /// # Errors
    /// [`SelectError::Upgrade`] when the target basis is too large, or a non-zero weight has
    /// no counterpart there (a lower order, or a full-basis interaction term into an
    /// independent basis).
    pub fn upgrade(&self, to: FourierSpec) -> Result<InitialValue, SelectError> {
        let fail = |reason: String| SelectError::Upgrade {
            from: format!("{:?}", self.fourier),
            to: format!("{to:?}"),
            reason,
        };
        let source = FourierBasis::new(self.fourier, vec![(0.0, 1.0); self.inputs])
            .map_err(|e| fail(e.to_string()))?;
        if source.len() != self.weights.len() {
            return Err(fail(format!(
                "{} weights for a basis of {} functions",
                self.weights.len(),
                source.len()
            )));
        }
        let target = FourierBasis::new(to, vec![(0.0, 1.0); self.inputs])
            .map_err(|e| fail(e.to_string()))?;
        let mut weights = vec![0.0; target.len()];
        let mut c = vec![0u32; self.inputs];
        let per = to.order as usize + 1;
        for (i, &w) in self.weights.iter().enumerate() {
            if w == 0.0 {
                continue;
            }
            source.coefficients_into(i, &mut c);
            let index = match to.kind {
                FourierKind::Full => {
                    if let Some(&k) = c.iter().find(|&&k| k > to.order) {
                        return Err(fail(format!("coefficient {k} exceeds order {}", to.order)));
                    }
                    c.iter().fold(0usize, |acc, &k| acc * per + k as usize)
                }
                FourierKind::Independent => {
                    let nonzero: Vec<usize> = (0..c.len()).filter(|&j| c[j] > 0).collect();
                    match nonzero.as_slice() {
                        // The constant: independent sources keep their block, others use 0.
                        [] => match self.fourier.kind {
                            FourierKind::Independent => {
                                (i / (self.fourier.order as usize + 1)) * per
                            }
                            FourierKind::Full => 0,
                        },
                        [j] if c[*j] <= to.order => j * per + c[*j] as usize,
                        [j] => {
                            return Err(fail(format!(
                                "coefficient {} exceeds order {}",
                                c[*j], to.order
                            )));
                        }
                        _ => {
                            return Err(fail(format!(
                                "feature {i} (c = {c:?}) couples several inputs"
                            )));
                        }
                    }
                }
            };
            weights[index] += w;
        }
        Ok(InitialValue {
            abstraction: self.abstraction.clone(),
            fourier: to,
            inputs: self.inputs,
            weights,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    fn spec(order: u32, kind: FourierKind) -> FourierSpec {
        FourierSpec { order, kind }
    }

    /// V(x) over `v`'s basis with inputs already in [0, 1].
    fn value(v: &InitialValue, x: &[f64]) -> f64 {
        let b = FourierBasis::new(v.fourier, vec![(0.0, 1.0); v.inputs]).unwrap();
        b.eval(x).iter().zip(&v.weights).map(|(p, w)| p * w).sum()
    }

    #[test]
    fn upgrades_preserve_the_function() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let cases = [
            (spec(2, FourierKind::Full), spec(5, FourierKind::Full)),
            (
                spec(2, FourierKind::Independent),
                spec(4, FourierKind::Independent),
            ),
            (
                spec(2, FourierKind::Independent),
                spec(3, FourierKind::Full),
            ),
            (spec(3, FourierKind::Full), spec(3, FourierKind::Full)),
        ];
        for (from, to) in cases {
            let n = from.num_features(3).unwrap();
            let v = InitialValue {
                abstraction: "a".into(),
                fourier: from,
                inputs: 3,
                weights: (0..n).map(|_| rng.random_range(-1.0..1.0)).collect(),
            };
            let u = v.upgrade(to).unwrap();
            assert_eq!(u.weights.len(), to.num_features(3).unwrap());
            for _ in 0..20 {
                let x: Vec<f64> = (0..3).map(|_| rng.random()).collect();
                let (a, b) = (value(&v, &x), value(&u, &x));
                assert!((a - b).abs() < 1e-10, "{from:?} → {to:?}: {a} vs {b}");
            }
        }
    }

    #[test]
    fn impossible_upgrades_are_refused_and_policies_copy_v() {
        let v = InitialValue {
            abstraction: "a".into(),
            fourier: spec(2, FourierKind::Full),
            inputs: 2,
            weights: vec![1.0; 9],
        };
        for to in [
            spec(1, FourierKind::Full),
            spec(4, FourierKind::Independent),
        ] {
            assert!(
                matches!(v.upgrade(to), Err(SelectError::Upgrade { .. })),
                "{to:?}"
            );
        }
        // Only separable terms: fine into an independent basis.
        let mut sep = v.clone();
        sep.weights = vec![0.5, 1.0, 2.0, 3.0, 0.0, 0.0, 4.0, 0.0, 0.0];
        let u = sep.upgrade(spec(2, FourierKind::Independent)).unwrap();
        assert_eq!(u.weights, vec![0.5, 3.0, 4.0, 0.0, 1.0, 2.0]);
        let p = v.to_policy(3);
        assert_eq!(p.weights.len(), 3);
        assert!(p.weights.iter().all(|w| w == &v.weights));
        let mut short = v.clone();
        short.weights.pop();
        assert!(short.upgrade(spec(3, FourierKind::Full)).is_err());
    }
}
