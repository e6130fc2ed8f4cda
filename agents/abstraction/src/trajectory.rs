//! Lines 1–14 of the seed's Fig. 4.2 for one sample trajectory: the incremental weighted
//! LSTD(1) statistics A, b, z, g, R_c, R_z, updated per sample (φ_t, r_t, ρ_t).
//!
//! Per sample, in the figure's order (old values on the right-hand sides, except that lines 13
//! and 14 read the g of line 12):
//!
//! ```text
//!  9  A   = ρ_t (A + φ_t φ_tᵀ)
//! 10  b   = ρ_t (b + r_t z + r_t φ_t)
//! 11  z   = γ ρ_t (z + φ_t)
//! 12  g   = ρ_t (γ² g + 1)
//! 13  R_c = ρ_t R_c + g r_t² + 2 ρ_t r_t R_z
//! 14  R_z = γ (ρ_t R_z + g r_t)
//! ```
//!
//! After samples 1..m these are exactly the weighted regression statistics of eq. 4.8 and the
//! R_c of eq. 4.9 for the Monte Carlo returns R_k = Σ_{j=k}^m γ^{j−k} r_j with weights
//! ρ̄_k = Π_{j=k}^m ρ_j — by induction on m: appending r_{m+1} adds γ^{m+1−k} r_{m+1} to every
//! R_k and multiplies every ρ̄_k by ρ_{m+1}; z carries Σ_k γ^{m+1−k} Π_{j=k}^m ρ_j φ_k,
//! g = Σ_k ρ̄_k γ^{2(m−k)} and R_z = Σ_k ρ̄_k γ^{m+1−k} R_k, which are the cross terms.
//! The seed's eq. 4.4 prints ρ̄_i = Π_{j=1}^m ρ_j (the same for every sample); the recursions
//! of Fig. 4.2 and the text ("a sample point's variance increases with the length of the
//! trajectory following it") both give the product from i to m, which is what this computes.
//!
//! Only the upper triangle of A is stored (i ≤ j; the rest stays 0): lines 9 is then one fused
//! pass over q(q+1)/2 entries per sample, the O(q²) of §4.1.2.

use nalgebra::{DMatrix, DVector};

/// Fig. 4.2's per-trajectory statistics over `q` features.
#[derive(Debug, Clone, PartialEq)]
pub struct TrajectoryStats {
    gamma: f64,
    /// Upper triangle of A (column-major, rows 0..=j of column j).
    a: DMatrix<f64>,
    b: DVector<f64>,
    z: DVector<f64>,
    g: f64,
    rc: f64,
    rz: f64,
    samples: u64,
    /// Σ_k ln ρ̄_k over the samples so far (for the constant term of eq. 4.5).
    log_rho_bar: f64,
    /// Σ_k ρ̄_k and Σ_k ρ̄_k² (for the effective sample sizes of [`crate::SampleCount`]).
    weight_sum: f64,
    weight_sq_sum: f64,
}

impl TrajectoryStats {
    /// Lines 1–5: A, b, z zero; R_c = R_z = g = 0. `q >= 1` features, discount `gamma`.
    pub fn new(q: usize, gamma: f64) -> TrajectoryStats {
        TrajectoryStats {
            gamma,
            a: DMatrix::zeros(q, q),
            b: DVector::zeros(q),
            z: DVector::zeros(q),
            g: 0.0,
            rc: 0.0,
            rz: 0.0,
            samples: 0,
            log_rho_bar: 0.0,
            weight_sum: 0.0,
            weight_sq_sum: 0.0,
        }
    }

    /// Number of features q.
    pub fn features(&self) -> usize {
        self.b.len()
    }

    /// Samples since the trajectory began.
    pub fn samples(&self) -> u64 {
        self.samples
    }

    pub fn is_empty(&self) -> bool {
        self.samples == 0
    }

    pub fn gamma(&self) -> f64 {
        self.gamma
    }

    /// Lines 8–14 for one sample with features `phi`, reward `reward` and weight `rho`.
    ///
    /// The caller guarantees `phi.len() == features()`, finite `phi` and `reward`, and
    /// `0 < rho <= 1` (the [`crate::Selector`] checks them before any statistic moves).
    pub fn push(&mut self, phi: &[f64], reward: f64, rho: f64) {
        debug_assert_eq!(phi.len(), self.features());
        let q = phi.len();
        let gamma = self.gamma;
        // Line 9 (upper triangle): A_ij = ρ (A_ij + φ_i φ_j), i ≤ j.
        let a = self.a.as_mut_slice();
        for (j, &pj) in phi.iter().enumerate() {
            let col = &mut a[j * q..j * q + j + 1];
            for (aij, &pi) in col.iter_mut().zip(&phi[..=j]) {
                *aij = rho * (*aij + pi * pj);
            }
        }
        // Lines 10 and 11 read the old z.
        for ((b, z), &p) in self.b.iter_mut().zip(self.z.iter_mut()).zip(phi) {
            *b = rho * (*b + reward * *z + reward * p);
            *z = gamma * rho * (*z + p);
        }
        // Line 12, then 13 and 14 with the new g; line 13 reads the old R_z.
        self.g = rho * (gamma * gamma * self.g + 1.0);
        self.rc = rho * self.rc + self.g * reward * reward + 2.0 * rho * reward * self.rz;
        self.rz = gamma * (rho * self.rz + self.g * reward);
        self.samples += 1;
        // Every ρ̄_k, the new sample's included, gains a factor ρ: Σ ln ρ̄ += n ln ρ.
        self.log_rho_bar += self.samples as f64 * rho.ln();
        self.weight_sum = rho * (self.weight_sum + 1.0);
        self.weight_sq_sum = rho * rho * (self.weight_sq_sum + 1.0);
    }

    /// The upper triangle of A (lower triangle zero).
    pub(crate) fn a_upper(&self) -> &DMatrix<f64> {
        &self.a
    }

    /// A as a full symmetric matrix.
    pub fn a(&self) -> DMatrix<f64> {
        crate::statistics::symmetric(&self.a)
    }

    pub fn b(&self) -> &DVector<f64> {
        &self.b
    }

    /// The eligibility vector z of line 11.
    pub fn z(&self) -> &DVector<f64> {
        &self.z
    }

    /// g of line 12.
    pub fn g(&self) -> f64 {
        self.g
    }

    /// R_c = Σ_k ρ̄_k R_k² (eq. 4.9).
    pub fn rc(&self) -> f64 {
        self.rc
    }

    /// R_z of line 14.
    pub fn rz(&self) -> f64 {
        self.rz
    }

    /// Σ_k ln ρ̄_k.
    pub fn log_rho_bar(&self) -> f64 {
        self.log_rho_bar
    }

    /// Σ_k ρ̄_k.
    pub fn weight_sum(&self) -> f64 {
        self.weight_sum
    }

    /// Σ_k ρ̄_k².
    pub fn weight_sq_sum(&self) -> f64 {
        self.weight_sq_sum
    }

    /// Back to lines 1–5 (a new trajectory), keeping the allocation.
    pub fn clear(&mut self) {
        self.a.fill(0.0);
        self.b.fill(0.0);
        self.z.fill(0.0);
        self.g = 0.0;
        self.rc = 0.0;
        self.rz = 0.0;
        self.samples = 0;
        self.log_rho_bar = 0.0;
        self.weight_sum = 0.0;
        self.weight_sq_sum = 0.0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_feature_by_hand() {
        // φ ≡ 1, rewards 1, 2, 3, γ = 0.5, ρ = 0.5.
        // Returns R = [1 + 1 + 0.75, 2 + 1.5, 3] = [2.75, 3.5, 3]; ρ̄ = [1/8, 1/4, 1/2].
        let mut t = TrajectoryStats::new(1, 0.5);
        for r in [1.0, 2.0, 3.0] {
            t.push(&[1.0], r, 0.5);
        }
        let w = [0.125, 0.25, 0.5];
        let ret = [2.75, 3.5, 3.0];
        let a: f64 = w.iter().sum();
        let b: f64 = w.iter().zip(ret).map(|(w, r)| w * r).sum();
        let rc: f64 = w.iter().zip(ret).map(|(w, r)| w * r * r).sum();
        assert!((t.a()[(0, 0)] - a).abs() < 1e-15);
        assert!((t.b()[0] - b).abs() < 1e-15);
        assert!((t.rc() - rc).abs() < 1e-14, "{} vs {rc}", t.rc());
        let lr: f64 = w.iter().map(|w: &f64| w.ln()).sum();
        assert!((t.log_rho_bar() - lr).abs() < 1e-14);
        assert!((t.weight_sum() - 0.875).abs() < 1e-15);
        assert!((t.weight_sq_sum() - 21.0 / 64.0).abs() < 1e-15);
        assert_eq!(t.samples(), 3);
        t.clear();
        assert!(t.is_empty() && t.rc() == 0.0 && t.a()[(0, 0)] == 0.0);
    }

    #[test]
    fn only_the_upper_triangle_is_stored_and_a_is_symmetric() {
        let mut t = TrajectoryStats::new(3, 1.0);
        t.push(&[1.0, 2.0, 3.0], 1.0, 0.9);
        t.push(&[0.5, -1.0, 0.25], -1.0, 0.9);
        let u = t.a_upper();
        assert_eq!((u[(1, 0)], u[(2, 0)], u[(2, 1)]), (0.0, 0.0, 0.0));
        let a = t.a();
        assert_eq!(a, a.transpose());
        let want = 0.9 * (0.9 * 2.0 + -0.5);
        assert!((a[(0, 1)] - want).abs() < 1e-15);
    }
}
