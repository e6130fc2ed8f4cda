//! LSTD(λ) policy evaluation (seed §2.1.1, eq. 2.9; Boyan 1999), incremental A and b, with the
//! regularised solve (A + ηI) w = b of the seed's eq. 4.7.
//!
//! Per transition s_t → s_{t+1} with reward r_{t+1}:
//! z_t = γλ z_{t−1} + φ(s_t) (z reset at each episode start),
//! A += z_t (φ(s_t) − γ φ(s_{t+1}))ᵀ, b += z_t r_{t+1}, with φ(terminal) = 0.
//!
//! The seed writes eq. 2.9 for γ = 1 and pairs z_i with [Φ(s_{i−1}) − Φ(s_i)]; as printed that
//! would give the trace of the transition's *end* state, which is an index slip: with z
//! holding φ up to the transition's start state, as here, it is Boyan's LSTD(λ) that the seed
//! cites. For λ = 0 this is Bradtke & Barto's LSTD, for λ = 1 a Monte Carlo regression.

use nalgebra::{DMatrix, DVector};

use crate::error::{LearnError, check_finite, check_len, check_range};

/// Why the LSTD system could not be solved.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LstdError {
    #[error(
        "A + {eta}·I is singular ({features} features, {samples} transitions): add data or regularise (η > 0)"
    )]
    Singular {
        eta: f64,
        features: usize,
        samples: u64,
    },
    #[error("invalid regularisation η = {0}: must be finite and >= 0")]
    Eta(f64),
    #[error(transparent)]
    Input(#[from] LearnError),
}

/// Incremental LSTD(λ) statistics over `k` features.
#[derive(Debug, Clone, PartialEq)]
pub struct Lstd {
    gamma: f64,
    lambda: f64,
    a: DMatrix<f64>,
    b: DVector<f64>,
    z: DVector<f64>,
    phi: DVector<f64>,
    diff: DVector<f64>,
    in_episode: bool,
    samples: u64,
}

impl Lstd {
    /// Empty statistics.
    ///
    /// # Errors
    /// `k == 0`, or γ, λ outside [0, 1].
    pub fn new(k: usize, gamma: f64, lambda: f64) -> Result<Lstd, LearnError> {
        if k == 0 {
            return Err(LearnError::Dimension {
                what: "LSTD features",
                got: 0,
                expected: 1,
            });
        }
        check_range("gamma", gamma, 0.0, 1.0)?;
        check_range("lambda", lambda, 0.0, 1.0)?;
        Ok(Lstd {
            gamma,
            lambda,
            a: DMatrix::zeros(k, k),
            b: DVector::zeros(k),
            z: DVector::zeros(k),
            phi: DVector::zeros(k),
            diff: DVector::zeros(k),
            in_episode: false,
            samples: 0,
        })
    }

    pub fn features(&self) -> usize {
        self.b.len()
    }

    /// Transitions added so far.
    pub fn samples(&self) -> u64 {
        self.samples
    }

    pub fn a(&self) -> &DMatrix<f64> {
        &self.a
    }

    pub fn b(&self) -> &DVector<f64> {
        &self.b
    }

    /// Starts an episode in a state with features `phi`: z = φ(s_0).
    ///
    /// # Errors
    /// Wrong length or non-finite features.
    pub fn begin(&mut self, phi: &[f64]) -> Result<(), LearnError> {
        check_len("features", phi.len(), self.features())?;
        check_finite("features", phi)?;
        self.phi.copy_from_slice(phi);
        self.z.copy_from(&self.phi);
        self.in_episode = true;
        Ok(())
    }

    /// Adds the transition from the current state with `reward` into a state with features
    /// `next` (`None` if terminal, which ends the episode).
    ///
    /// # Errors
    /// No episode begun, wrong length or non-finite values.
    pub fn step(&mut self, reward: f64, next: Option<&[f64]>) -> Result<(), LearnError> {
        if !self.in_episode {
            return Err(LearnError::NotStarted);
        }
        if !reward.is_finite() {
            return Err(LearnError::NonFinite { what: "reward" });
        }
        match next {
            Some(n) => {
                check_len("features", n.len(), self.features())?;
                check_finite("features", n)?;
                for ((d, &p), &q) in self.diff.iter_mut().zip(self.phi.iter()).zip(n) {
                    *d = p - self.gamma * q;
                }
            }
            None => self.diff.copy_from(&self.phi),
        }
        // A += z diffᵀ; b += r z.
        self.a.ger(1.0, &self.z, &self.diff, 1.0);
        self.b.axpy(reward, &self.z, 1.0);
        self.samples += 1;
        match next {
            Some(n) => {
                self.phi.copy_from_slice(n);
                self.z *= self.gamma * self.lambda;
                self.z += &self.phi;
            }
            None => self.in_episode = false,
        }
        Ok(())
    }

    /// w solving (A + ηI) w = b by LU with partial pivoting.
    ///
    /// # Errors
    /// η negative or non-finite; a singular system (or one whose solution is not finite).
    pub fn solve(&self, eta: f64) -> Result<Vec<f64>, LstdError> {
        solve_regularised(&self.a, &self.b, eta).map_err(|e| match e {
            LstdError::Singular { eta, features, .. } => LstdError::Singular {
                eta,
                features,
                samples: self.samples,
            },
            other => other,
        })
    }
}

/// `A + ηI` after checking η and the sizes (`names` name A's rows and columns in errors).
fn regularised(
    a: &DMatrix<f64>,
    b: &DVector<f64>,
    eta: f64,
    (rows, cols): (&'static str, &'static str),
) -> Result<DMatrix<f64>, LstdError> {
    if !(eta.is_finite() && eta >= 0.0) {
        return Err(LstdError::Eta(eta));
    }
    let k = b.len();
    check_len(rows, a.nrows(), k)?;
    check_len(cols, a.ncols(), k)?;
    let mut m = a.clone();
    for i in 0..k {
        m[(i, i)] += eta;
    }
    Ok(m)
}

fn singular(eta: f64, features: usize) -> LstdError {
    LstdError::Singular {
        eta,
        features,
        samples: 0,
    }
}

/// w solving (A + ηI) w = b (square A) by LU with partial pivoting.
///
/// # Errors
/// η negative or non-finite, mismatched sizes, or a singular system.
pub fn solve_regularised(
    a: &DMatrix<f64>,
    b: &DVector<f64>,
    eta: f64,
) -> Result<Vec<f64>, LstdError> {
    let m = regularised(a, b, eta, ("LSTD matrix rows", "LSTD matrix columns"))?;
    let w = m.lu().solve(b).ok_or_else(|| singular(eta, b.len()))?;
    if w.iter().all(|x| x.is_finite()) {
        Ok(w.iter().copied().collect())
    } else {
        Err(singular(eta, b.len()))
    }
}

/// w solving (A + ηI) w = b for symmetric positive semi-definite A (e.g. the regression
/// statistics of seed eq. 4.8) by Cholesky.
///
/// # Errors
/// η negative or non-finite, mismatched sizes, or A + ηI not positive definite.
pub fn solve_regularised_spd(
    a: &DMatrix<f64>,
    b: &DVector<f64>,
    eta: f64,
) -> Result<Vec<f64>, LstdError> {
    let m = regularised(a, b, eta, ("matrix rows", "matrix columns"))?;
    let chol = m.cholesky().ok_or_else(|| singular(eta, b.len()))?;
    Ok(chol.solve(b).iter().copied().collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn one_hot(i: usize, k: usize) -> Vec<f64> {
        let mut v = vec![0.0; k];
        v[i] = 1.0;
        v
    }

    #[test]
    fn deterministic_chain_closed_form_for_every_lambda() {
        // 0 → 1 → 2 → terminal with rewards 1, 2, 4 and γ = 0.5:
        // V(2) = 4, V(1) = 2 + 0.5·4 = 4, V(0) = 1 + 0.5·4 = 3.
        for lambda in [0.0, 0.5, 1.0] {
            let mut l = Lstd::new(3, 0.5, lambda).unwrap();
            for _ in 0..3 {
                l.begin(&one_hot(0, 3)).unwrap();
                l.step(1.0, Some(&one_hot(1, 3))).unwrap();
                l.step(2.0, Some(&one_hot(2, 3))).unwrap();
                l.step(4.0, None).unwrap();
            }
            let w = l.solve(0.0).unwrap();
            for (got, want) in w.iter().zip([3.0, 4.0, 4.0]) {
                assert!((got - want).abs() < 1e-12, "λ = {lambda}: {w:?}");
            }
        }
    }

    #[test]
    fn stochastic_chain_matches_the_certainty_equivalent_model() {
        // A random walk on 5 states (ends terminate); LSTD(0) with one-hot features equals the
        // value of the empirical model: V = (I − γ P̂)⁻¹ R̂ from the transition counts.
        use rand::{Rng, SeedableRng};
        let (k, gamma) = (5usize, 0.9);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let mut l = Lstd::new(k, gamma, 0.0).unwrap();
        let mut counts = vec![vec![0.0; k]; k];
        let mut visits = vec![0.0; k];
        let mut rsum = vec![0.0; k];
        for _ in 0..300 {
            let mut s = 2usize;
            l.begin(&one_hot(s, k)).unwrap();
            loop {
                let right = rng.random::<bool>();
                let r = if right { 1.0 } else { -0.5 };
                visits[s] += 1.0;
                rsum[s] += r;
                let next = if right { s + 1 } else { s.wrapping_sub(1) };
                if next >= k {
                    l.step(r, None).unwrap();
                    break;
                }
                counts[s][next] += 1.0;
                l.step(r, Some(&one_hot(next, k))).unwrap();
                s = next;
            }
        }
        // Solve (I − γP̂) V = R̂ directly.
        let mut m = DMatrix::<f64>::identity(k, k);
        let mut r = DVector::<f64>::zeros(k);
        for s in 0..k {
            r[s] = rsum[s] / visits[s];
            for t in 0..k {
                m[(s, t)] -= gamma * counts[s][t] / visits[s];
            }
        }
        let v = m.lu().solve(&r).unwrap();
        let w = l.solve(0.0).unwrap();
        for s in 0..k {
            assert!(
                (w[s] - v[s]).abs() < 1e-9,
                "state {s}: {} vs {}",
                w[s],
                v[s]
            );
        }
    }

    #[test]
    fn singular_systems_are_reported_and_regularisation_fixes_them() {
        let mut l = Lstd::new(2, 1.0, 0.0).unwrap();
        l.begin(&[1.0, 0.0]).unwrap();
        l.step(1.0, None).unwrap();
        // Feature 1 never seen: A = [[1, 0], [0, 0]].
        let e = l.solve(0.0).unwrap_err();
        assert!(matches!(e, LstdError::Singular { samples: 1, .. }), "{e}");
        assert!(e.to_string().contains("singular"));
        let w = l.solve(0.5).unwrap();
        assert!((w[0] - 1.0 / 1.5).abs() < 1e-15 && w[1] == 0.0);
        assert!(matches!(l.solve(-1.0), Err(LstdError::Eta(_))));
        assert!(matches!(l.step(0.0, None), Err(LearnError::NotStarted)));
        let a = DMatrix::from_row_slice(2, 2, &[2.0, 1.0, 1.0, 2.0]);
        let b = DVector::from_row_slice(&[3.0, 3.0]);
        let w = solve_regularised_spd(&a, &b, 0.0).unwrap();
        assert!((w[0] - 1.0).abs() < 1e-14 && (w[1] - 1.0).abs() < 1e-14);
        assert!(solve_regularised_spd(&DMatrix::zeros(2, 2), &b, 0.0).is_err());
    }
}
