//! The merge-basis statistics of every particle's segment at O(1) per step and particle:
//! running totals over the whole trajectory per model, and per particle a snapshot of them
//! taken where its segment starts (seed §5.2.2 needs "two sets of sufficient statistics
//! during segmentation"; the higher-order one would otherwise cost O(m²) per particle per
//! step).
//!
//! With totals C_t = Σ_{k≤t} φ_kφ_kᵀ, the trace Z_t = γZ_{t−1} + φ_t and B_t = Σ_{k≤t} r_k Z_k,
//! a segment s..=t has A = C_t − C_{s−1}, z = Z_t − γ^{t−s+1} Z_{s−1} and
//! b = Σ_{k=s}^t r_k (Z_k − γ^{k−s+1} Z_{s−1}) = (B_t − B_{s−1}) − γ ρ Z_{s−1} with the scalar
//! ρ = Σ_{k=s}^t γ^{k−s} r_k; its ΣR², tr1, tr2 and n do not depend on the basis and are the
//! segmentation statistics' own.

use nalgebra::{DMatrix, DVector};

use crate::stats::SegmentStats;

/// Running totals of one model's merge basis over the trajectory so far.
#[derive(Debug, Clone)]
pub(crate) struct MergeTotals {
    gamma: f64,
    /// Lower triangle of C.
    c: DMatrix<f64>,
    b: DVector<f64>,
    z: DVector<f64>,
}

/// A particle's snapshot of the totals just before its segment, and its ρ.
#[derive(Debug, Clone)]
pub(crate) struct MergeStart {
    c0: DMatrix<f64>,
    b0: DVector<f64>,
    z0: DVector<f64>,
    /// ρ = Σ_{k=s}^t γ^{k−s} r_k.
    rho: f64,
    /// γ^{t−s+1} after step t (γ^0 = 1 before the first).
    power: f64,
}

impl MergeTotals {
    pub fn new(m: usize, gamma: f64) -> MergeTotals {
        MergeTotals {
            gamma,
            c: DMatrix::zeros(m, m),
            b: DVector::zeros(m),
            z: DVector::zeros(m),
        }
    }

    /// One step of the trajectory with merge features `phi` and reward `reward`.
    pub fn push(&mut self, phi: &[f64], reward: f64) {
        let m = phi.len();
        let c = self.c.as_mut_slice();
        for (j, &pj) in phi.iter().enumerate() {
            let col = &mut c[j * m + j..(j + 1) * m];
            for (cij, &pi) in col.iter_mut().zip(&phi[j..]) {
                *cij += pi * pj;
            }
        }
        for ((z, b), &p) in self.z.iter_mut().zip(self.b.iter_mut()).zip(phi) {
            *z = self.gamma * *z + p;
            *b += reward * *z;
        }
    }

    /// The snapshot for a segment starting at the next step.
    pub fn start(&self) -> MergeStart {
        MergeStart {
            c0: self.c.clone(),
            b0: self.b.clone(),
            z0: self.z.clone(),
            rho: 0.0,
            power: 1.0,
        }
    }

    pub fn clear(&mut self) {
        self.c.fill(0.0);
        self.b.fill(0.0);
        self.z.fill(0.0);
    }
}

impl MergeStart {
    /// The segment's next reward (after [`MergeTotals::push`] of the same step).
    pub fn push(&mut self, reward: f64, gamma: f64) {
        self.rho += self.power * reward;
        self.power *= gamma;
    }

    /// The segment's merge statistics now; `segment` gives the basis-free scalars.
    pub fn stats(&self, totals: &MergeTotals, segment: &SegmentStats) -> SegmentStats {
        let a = &totals.c - &self.c0;
        let b = &totals.b - &self.b0 - &self.z0 * (totals.gamma * self.rho);
        let z = &totals.z - &self.z0 * self.power;
        SegmentStats::from_parts(segment, a, b, z)
    }
}
