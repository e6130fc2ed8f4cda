//! The sufficient statistics summed over p sample trajectories (seed §4.1.2): A = Σ A_i,
//! b = Σ b_i, R_c = Σ R_ci, the sample count m that lines 15–21 of Fig. 4.2 use, and the sums
//! of the weights ρ̄ for the effective sample sizes of [`SampleCount`].

use nalgebra::{DMatrix, DVector};

use crate::trajectory::TrajectoryStats;
use skillbus_wire::msg::SampleCount;

/// Summed statistics of finished trajectories over `q` features.
#[derive(Debug, Clone, PartialEq)]
pub struct Statistics {
    /// Upper triangle of A (lower triangle zero).
    a: DMatrix<f64>,
    b: DVector<f64>,
    rc: f64,
    samples: u64,
    trajectories: u64,
    log_rho_bar: f64,
    weight_sum: f64,
    weight_sq_sum: f64,
}

impl Statistics {
    /// No data over `q` features.
    pub fn new(q: usize) -> Statistics {
        Statistics {
            a: DMatrix::zeros(q, q),
            b: DVector::zeros(q),
            rc: 0.0,
            samples: 0,
            trajectories: 0,
            log_rho_bar: 0.0,
            weight_sum: 0.0,
            weight_sq_sum: 0.0,
        }
    }

    /// Number of features q.
    pub fn features(&self) -> usize {
        self.b.len()
    }

    /// m: samples over all trajectories.
    pub fn samples(&self) -> u64 {
        self.samples
    }

    /// p: trajectories summed (empty ones are not counted).
    pub fn trajectories(&self) -> u64 {
        self.trajectories
    }

    pub fn is_empty(&self) -> bool {
        self.samples == 0
    }

    /// Adds one finished trajectory's A_i, b_i, R_ci (§4.1.2). An empty trajectory adds
    /// nothing. The caller guarantees the same feature count.
    pub fn add_trajectory(&mut self, t: &TrajectoryStats) {
        debug_assert_eq!(t.features(), self.features());
        if t.is_empty() {
            return;
        }
        self.a += t.a_upper();
        self.b += t.b();
        self.rc += t.rc();
        self.samples += t.samples();
        self.trajectories += 1;
        self.log_rho_bar += t.log_rho_bar();
        self.weight_sum += t.weight_sum();
        self.weight_sq_sum += t.weight_sq_sum();
    }

    /// Adds another summary over the same features (e.g. statistics gathered elsewhere).
    ///
    /// Returns `false`, changing nothing, when the feature counts differ.
    pub fn merge(&mut self, other: &Statistics) -> bool {
        if other.features() != self.features() {
            return false;
        }
        self.a += &other.a;
        self.b += &other.b;
        self.rc += other.rc;
        self.samples += other.samples;
        self.trajectories += other.trajectories;
        self.log_rho_bar += other.log_rho_bar;
        self.weight_sum += other.weight_sum;
        self.weight_sq_sum += other.weight_sq_sum;
        true
    }

    /// A = Σ_j ρ̄_j φ_j φ_jᵀ (eq. 4.8) as a full symmetric matrix.
    pub fn a(&self) -> DMatrix<f64> {
        symmetric(&self.a)
    }

    /// b = Σ_j ρ̄_j R_j φ_j (eq. 4.8).
    pub fn b(&self) -> &DVector<f64> {
        &self.b
    }

    /// R_c = Σ_j ρ̄_j R_j² (eq. 4.9).
    pub fn rc(&self) -> f64 {
        self.rc
    }

    /// Σ_j ln ρ̄_j (the last term of eq. 4.5).
    pub fn log_rho_bar(&self) -> f64 {
        self.log_rho_bar
    }

    /// Σ_j ρ̄_j over every sample of every trajectory.
    pub fn weight_sum(&self) -> f64 {
        self.weight_sum
    }

    /// Σ_j ρ̄_j².
    pub fn weight_sq_sum(&self) -> f64 {
        self.weight_sq_sum
    }

    /// n of the likelihood and the BIC penalty under `count`: m, Σ ρ̄ or (Σ ρ̄)²/Σ ρ̄²
    /// (0 without samples). Both effective sizes are at most m and equal m when every ρ = 1;
    /// Kish's is at least 1 (Cauchy–Schwarz both ways) while Σ ρ̄ may fall below 1 for small ρ.
    pub fn sample_size(&self, count: SampleCount) -> f64 {
        if self.samples == 0 {
            return 0.0;
        }
        match count {
            SampleCount::Samples => self.samples as f64,
            SampleCount::WeightSum => self.weight_sum,
            SampleCount::Kish => {
                if self.weight_sq_sum > 0.0 {
                    self.weight_sum * self.weight_sum / self.weight_sq_sum
                } else {
                    0.0
                }
            }
        }
    }

    /// N of β = N/e: m for [`SampleCount::Samples`] (eq. 4.7 as printed), Σ ρ̄ otherwise
    /// (the precision of a sample of weight 1).
    pub fn precision_count(&self, count: SampleCount) -> f64 {
        match count {
            SampleCount::Samples => self.samples as f64,
            SampleCount::WeightSum | SampleCount::Kish => self.weight_sum,
        }
    }
}

/// The full symmetric matrix from an upper triangle (lower triangle ignored).
pub(crate) fn symmetric(upper: &DMatrix<f64>) -> DMatrix<f64> {
    let mut m = upper.clone();
    m.fill_lower_triangle_with_upper_triangle();
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sums_trajectories_and_skips_empty_ones() {
        let mut t1 = TrajectoryStats::new(2, 1.0);
        t1.push(&[1.0, 0.5], 2.0, 1.0);
        let mut t2 = TrajectoryStats::new(2, 1.0);
        t2.push(&[1.0, -0.5], 1.0, 1.0);
        t2.push(&[1.0, 0.0], 1.0, 1.0);
        let mut s = Statistics::new(2);
        s.add_trajectory(&t1);
        s.add_trajectory(&TrajectoryStats::new(2, 1.0));
        s.add_trajectory(&t2);
        assert_eq!((s.samples(), s.trajectories()), (3, 2));
        // Returns: 2 | 2, 1. A = φφᵀ summed, b = Σ R φ, R_c = 4 + 4 + 1.
        assert_eq!(s.a(), DMatrix::from_row_slice(2, 2, &[3.0, 0.0, 0.0, 0.5]));
        assert_eq!(s.b().as_slice(), &[5.0, 0.0]);
        assert_eq!(s.rc(), 9.0);
        let mut both = Statistics::new(2);
        assert!(both.merge(&s) && both.merge(&s));
        assert_eq!(both.samples(), 6);
        assert_eq!(both.rc(), 18.0);
        // ρ = 1: every count is m.
        for c in SampleCount::ALL {
            assert_eq!(both.sample_size(c), 6.0, "{c}");
            assert_eq!(both.precision_count(c), 6.0, "{c}");
        }
        assert!(!both.merge(&Statistics::new(3)));
    }
}
