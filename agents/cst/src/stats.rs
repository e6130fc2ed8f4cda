//! A segment's sufficient statistics for one model (seed Fig. 5.4), updated per step from the
//! features φ_t and the reward r_t, with the returns R_i as regression targets through traces:
//! no transition is stored.
//!
//! Per step, in DESIGN §5's order (old values on the right):
//!
//! ```text
//! z   ← γ z + φ_t
//! A   += φ_t φ_tᵀ
//! b   += r_t z
//! tr1 ← 1 + γ² tr1
//! ΣR² += r_t² tr1 + 2γ r_t tr2
//! tr2 ← γ tr2 + r_t tr1
//! ```
//!
//! After steps s..=t these are A = Σ φ_i φ_iᵀ, b = Σ R_i φ_i and ΣR² = Σ R_i² for the returns
//! R_i = Σ_{k=i}^{t} γ^{k−i} r_k truncated at the segment's last step: by induction on t, a
//! new reward adds γ^{t−i} r_t to every R_i; z = Σ γ^{t−i} φ_i carries that into b,
//! tr1 = Σ γ^{2(t−i)} and tr2 = Σ γ^{t−i} R_i carry the square's two new terms. With γ = 0 the
//! reward is the regression target itself (plain Bayesian linear regression, seed Fig. 5.1).
//!
//! Only the lower triangle of A is stored (nalgebra's Cholesky reads only that).

use nalgebra::{DMatrix, DVector};

use crate::error::CstError;

/// Fig. 5.4's statistics of one segment under one model with m features.
#[derive(Debug, Clone, PartialEq)]
pub struct SegmentStats {
    gamma: f64,
    /// Lower triangle of A (upper part zero).
    a: DMatrix<f64>,
    b: DVector<f64>,
    z: DVector<f64>,
    tr1: f64,
    tr2: f64,
    sum_r2: f64,
    n: u64,
}

impl SegmentStats {
    /// Empty statistics (Fig. 5.4 lines 2–7) over `m` features with discount `gamma`.
    pub fn new(m: usize, gamma: f64) -> SegmentStats {
        SegmentStats {
            gamma,
            a: DMatrix::zeros(m, m),
            b: DVector::zeros(m),
            z: DVector::zeros(m),
            tr1: 0.0,
            tr2: 0.0,
            sum_r2: 0.0,
            n: 0,
        }
    }

    /// Statistics over another basis for the same steps: `a` (lower triangle), `b` and `z`
    /// from it, the basis-free scalars (ΣR², tr1, tr2, n, γ) from `like`.
    pub(crate) fn from_parts(
        like: &SegmentStats,
        a: DMatrix<f64>,
        b: DVector<f64>,
        z: DVector<f64>,
    ) -> SegmentStats {
        SegmentStats {
            a,
            b,
            z,
            ..like.clone_scalars()
        }
    }

    fn clone_scalars(&self) -> SegmentStats {
        SegmentStats {
            gamma: self.gamma,
            a: DMatrix::zeros(0, 0),
            b: DVector::zeros(0),
            z: DVector::zeros(0),
            tr1: self.tr1,
            tr2: self.tr2,
            sum_r2: self.sum_r2,
            n: self.n,
        }
    }

    /// One step with features `phi` and reward `reward` (Fig. 5.4 lines 9–16). The caller
    /// guarantees `phi.len() == features()` and finite values.
    pub fn push(&mut self, phi: &[f64], reward: f64) {
        debug_assert_eq!(phi.len(), self.features());
        let m = phi.len();
        let g = self.gamma;
        let a = self.a.as_mut_slice();
        for (j, &pj) in phi.iter().enumerate() {
            // Column j, rows j..m (column-major).
            let col = &mut a[j * m + j..(j + 1) * m];
            for (aij, &pi) in col.iter_mut().zip(&phi[j..]) {
                *aij += pi * pj;
            }
        }
        for ((z, b), &p) in self.z.iter_mut().zip(self.b.iter_mut()).zip(phi) {
            *z = g * *z + p;
            *b += reward * *z;
        }
        self.tr1 = 1.0 + g * g * self.tr1;
        self.sum_r2 += reward * reward * self.tr1 + 2.0 * g * reward * self.tr2;
        self.tr2 = g * self.tr2 + reward * self.tr1;
        self.n += 1;
    }

    /// Number of features m.
    pub fn features(&self) -> usize {
        self.b.len()
    }

    /// Number of steps n.
    pub fn points(&self) -> u64 {
        self.n
    }

    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    pub fn gamma(&self) -> f64 {
        self.gamma
    }

    /// The lower triangle of A (upper part zero).
    pub fn a_lower(&self) -> &DMatrix<f64> {
        &self.a
    }

    /// A = Σ φ_i φ_iᵀ as a full symmetric matrix.
    pub fn a(&self) -> DMatrix<f64> {
        let mut full = self.a.clone();
        full.fill_upper_triangle_with_lower_triangle();
        full
    }

    /// b = Σ R_i φ_i.
    pub fn b(&self) -> &DVector<f64> {
        &self.b
    }

    /// Σ R_i².
    pub fn sum_r2(&self) -> f64 {
        self.sum_r2
    }

    /// The trace z = Σ γ^{t−i} φ_i.
    pub fn z(&self) -> &DVector<f64> {
        &self.z
    }

    /// tr1 = Σ γ^{2(t−i)}.
    pub fn tr1(&self) -> f64 {
        self.tr1
    }

    /// tr2 = Σ γ^{t−i} R_i.
    pub fn tr2(&self) -> f64 {
        self.tr2
    }

    /// The statistics of the union of two segments' data under one model (seed §5.2.2:
    /// A_a + A_b, b_a + b_b, R_a + R_b, n_a + n_b). The traces are those of `self` (a union is
    /// not continued).
    ///
    /// # Errors
    /// Different feature counts or discounts.
    pub fn combined(&self, other: &SegmentStats) -> Result<SegmentStats, CstError> {
        if self.features() != other.features() {
            return Err(CstError::Incompatible {
                reason: "feature counts differ",
            });
        }
        if self.gamma.to_bits() != other.gamma.to_bits() {
            return Err(CstError::Incompatible {
                reason: "discounts differ",
            });
        }
        let mut out = self.clone();
        out.a += &other.a;
        out.b += &other.b;
        out.sum_r2 += other.sum_r2;
        out.n += other.n;
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use rand::{Rng, SeedableRng};

    /// The statistics computed from stored data: returns truncated at the last step.
    fn direct(phis: &[Vec<f64>], rewards: &[f64], gamma: f64) -> (DMatrix<f64>, DVector<f64>, f64) {
        let m = phis[0].len();
        let t = rewards.len();
        let mut a = DMatrix::zeros(m, m);
        let mut b = DVector::zeros(m);
        let mut r2 = 0.0;
        for (i, phi) in phis.iter().enumerate().take(t) {
            let ret: f64 = (i..t)
                .map(|k| gamma.powi((k - i) as i32) * rewards[k])
                .sum();
            let phi = DVector::from_column_slice(phi);
            a += &phi * phi.transpose();
            b += &phi * ret;
            r2 += ret * ret;
        }
        (a, b, r2)
    }

    #[test]
    fn traces_give_the_returns_statistics() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        for gamma in [0.0, 0.5, 0.99, 1.0] {
            let phis: Vec<Vec<f64>> = (0..40)
                .map(|_| (0..3).map(|_| rng.random_range(-1.0..1.0)).collect())
                .collect();
            let rewards: Vec<f64> = (0..40).map(|_| rng.random_range(-2.0..1.0)).collect();
            let mut s = SegmentStats::new(3, gamma);
            for (t, (phi, &r)) in phis.iter().zip(&rewards).enumerate() {
                s.push(phi, r);
                let (a, b, r2) = direct(&phis[..=t], &rewards[..=t], gamma);
                assert!((s.a() - a).abs().max() < 1e-9, "gamma {gamma} t {t}");
                assert!((s.b() - b).abs().max() < 1e-9, "gamma {gamma} t {t}");
                assert!(
                    (s.sum_r2() - r2).abs() < 1e-9 * r2.max(1.0),
                    "gamma {gamma} t {t}"
                );
            }
            assert_eq!(s.points(), 40);
            // Only the lower triangle is stored.
            assert_eq!(s.a_lower()[(0, 2)], 0.0);
        }
    }

    #[test]
    fn combined_adds_the_additive_parts() {
        let mut x = SegmentStats::new(2, 0.9);
        let mut y = SegmentStats::new(2, 0.9);
        x.push(&[1.0, 2.0], 1.0);
        y.push(&[0.5, -1.0], 3.0);
        y.push(&[1.0, 0.0], -1.0);
        let c = x.combined(&y).unwrap();
        assert_eq!(c.points(), 3);
        assert!((c.a() - (x.a() + y.a())).abs().max() < 1e-15);
        assert!((c.sum_r2() - (x.sum_r2() + y.sum_r2())).abs() < 1e-12);
        assert!(x.combined(&SegmentStats::new(3, 0.9)).is_err());
        assert!(x.combined(&SegmentStats::new(2, 0.5)).is_err());
    }
}
