//! Lines 15–21 of the seed's Fig. 4.2: from the summed statistics, the MAP weights
//! w = (A + ηI)⁻¹ b (eq. 4.7), the weighted squared error e (eq. 4.9), the noise precision
//! β = m/e (eq. 4.7), the log-likelihood (eq. 4.5) and the BIC (eq. 4.1).
//!
//! **Where the error comes from.** No transition is stored, so e is recovered from the
//! identity e(w) = wᵀAw − 2w·b + R_c (eq. 4.9), which holds for *any* w (it is Σ ρ̄_j
//! (w·φ_j − R_j)² expanded). It is evaluated at the computed w itself, so an inexact solve
//! costs nothing beyond the fit it really gives (e is stationary at the exact w). What it does
//! lose is cancellation: when the fit is good, e is the small difference of terms of size R_c,
//! and its absolute rounding error is about (q + m)·ε·(|w|ᵀ|A||w| + 2|w|·|b| + R_c) (dot
//! products of q terms, statistics summed over m samples). That bound is computed alongside;
//! an e at or below it is indistinguishable from a perfect fit and is floored to the bound
//! (flagged [`Fit::floored`]) instead of giving β = ∞ — this happens when an abstraction has
//! about as many features as samples, where BIC is no longer a meaningful approximation.
//!
//! **Log space.** With β = m/e, −(β/2)e is exactly −m/2, and (m/2) ln β = (m/2)(ln m − ln e),
//! so the log-likelihood is formed from ln e without forming β (which may overflow).
//!
//! **The sample size** ([`SampleCount`]). Fig. 4.2 counts every sample: β = m/e, ll =
//! −m/2 + (m/2) ln β, penalty ½|Φ| ln m. That is the maximum likelihood of eq. 4.5's model, in
//! which sample j has variance (βρ̄_j)⁻¹, but with ρ < 1 e rests on the last ≈ 1/(1−ρ) samples
//! of each trajectory (ρ̄_j = ρ^(m_i−j+1) underflows to nothing for the others) while the
//! likelihood and the penalty still grow with all m. The alternative reads ρ̄_j as the fraction
//! of sample j that counts (a weighted likelihood Σ_j ρ̄_j ln N(R_j; w·φ_j, β⁻¹)): β = Σρ̄/e,
//! the precision of a sample of weight 1, and ll = −n/2 + (n/2) ln β, penalty ½|Φ| ln n with n
//! = Σρ̄ ([`SampleCount::WeightSum`]) or with the weights rescaled to sum to Kish's effective
//! size n = (Σρ̄)²/Σρ̄² ([`SampleCount::Kish`]; β is unchanged by that rescaling, −(β/2)e'
//! is −n/2 again). All three coincide when every ρ = 1.

use nalgebra::{DMatrix, DVector};

use crate::config::SampleCount;
use crate::error::SelectError;
use crate::statistics::Statistics;

/// One abstraction's fit and score.
#[derive(Debug, Clone, PartialEq)]
pub struct Fit {
    /// w = (A + ηI)⁻¹ b: the state-value function V(s) = w·φ(σ(s)) over the basis.
    pub weights: Vec<f64>,
    /// e used for β and the likelihood: `error_raw`, or the rounding bound when floored.
    pub error: f64,
    /// e = wᵀAw − 2w·b + R_c as computed (eq. 4.9; Fig. 4.2 line 17).
    pub error_raw: f64,
    /// The rounding-error bound of `error_raw` (see the module docs).
    pub error_tolerance: f64,
    /// `error_raw` was at or below its rounding bound (a numerically perfect fit).
    pub floored: bool,
    /// ln β = ln N − ln e (Fig. 4.2 line 18; N = m, or Σ ρ̄ for an effective count).
    pub ln_beta: f64,
    /// ll = −n/2 + (n/2) ln β (Fig. 4.2 line 20 with n = m: eq. 4.5 without the terms common
    /// to every abstraction).
    pub log_likelihood: f64,
    /// Eq. 4.5 in full: ll − (n/2) ln 2π, plus ½ Σ ln ρ̄_j for n = m (the weighted likelihood
    /// has no such term).
    pub log_likelihood_full: f64,
    /// BIC = ll − ½ |Φ_i| ln n (eq. 4.1; Fig. 4.2 line 21).
    pub bic: f64,
    /// m.
    pub samples: u64,
    /// n of the likelihood and the penalty: m, Σ ρ̄ or (Σ ρ̄)²/Σ ρ̄² ([`SampleCount`]).
    pub effective_samples: f64,
    /// |Φ_i|, the parameter count of eq. 4.1 as the seed's figure counts it (the weights; β is
    /// common to every abstraction and left out).
    pub parameters: usize,
}

impl Fit {
    /// β = m/e (may be +∞ for a floored e of a tiny scale).
    pub fn beta(&self) -> f64 {
        self.ln_beta.exp()
    }
}

/// Fits `stats` with regularisation `eta` and sample size `count`; `name` labels errors.
///
/// Solves by Cholesky: A + ηI is symmetric positive semi-definite (definite for η > 0), so a
/// failed factorisation or a numerically zero pivot means a singular system (see [`solve_spd`]).
///
/// # Errors
/// [`SelectError::EmptyData`] without samples, [`SelectError::Singular`] for a (numerically)
/// singular A + ηI, [`SelectError::Parameter`] for a bad η.
pub fn fit(
    stats: &Statistics,
    eta: f64,
    count: SampleCount,
    name: &str,
) -> Result<Fit, SelectError> {
    crate::config::check_eta(eta)?;
    if stats.is_empty() {
        return Err(SelectError::EmptyData(
            "no samples in finished trajectories",
        ));
    }
    let q = stats.features();
    let m = stats.samples();
    let a = stats.a();
    let b = stats.b();
    let singular = || SelectError::Singular {
        abstraction: name.to_owned(),
        features: q,
        samples: m,
        eta,
    };
    let w = solve_spd(a.clone(), b, eta).ok_or_else(singular)?;
    // One pass over A (column-major) for A w and |A||w|.
    let mut aw = DVector::<f64>::zeros(q);
    let mut abs_aw = DVector::<f64>::zeros(q);
    for (j, &wj) in w.iter().enumerate() {
        let col = a.column(j);
        for ((o, oa), &aij) in aw.iter_mut().zip(abs_aw.iter_mut()).zip(col.iter()) {
            *o += aij * wj;
            *oa += aij.abs() * wj.abs();
        }
    }
    let (mut waw, mut wb, mut abs_waw, mut abs_wb) = (0.0, 0.0, 0.0, 0.0);
    for i in 0..q {
        waw += w[i] * aw[i];
        wb += w[i] * b[i];
        abs_waw += w[i].abs() * abs_aw[i];
        abs_wb += (w[i] * b[i]).abs();
    }
    let rc = stats.rc();
    let error_raw = waw - 2.0 * wb + rc;
    let error_tolerance =
        (q as f64 + m as f64 + 4.0) * f64::EPSILON * (abs_waw + 2.0 * abs_wb + rc.abs());
    let floored = error_raw.is_nan() || error_raw <= error_tolerance;
    let error = if floored {
        error_tolerance.max(f64::MIN_POSITIVE)
    } else {
        error_raw
    };
    let n = stats.sample_size(count);
    if n.is_nan() || n <= 0.0 {
        return Err(SelectError::EmptyData(
            "the weights of the samples sum to zero (every ρ̄ underflowed)",
        ));
    }
    let ln_n = n.ln();
    let ln_beta = stats.precision_count(count).ln() - error.ln();
    let log_likelihood = -0.5 * n + 0.5 * n * ln_beta;
    let heteroscedastic = match count {
        SampleCount::Samples => 0.5 * stats.log_rho_bar(),
        SampleCount::WeightSum | SampleCount::Kish => 0.0,
    };
    let log_likelihood_full =
        log_likelihood - 0.5 * n * std::f64::consts::TAU.ln() + heteroscedastic;
    let bic = log_likelihood - 0.5 * q as f64 * ln_n;
    Ok(Fit {
        weights: w,
        error,
        error_raw,
        error_tolerance,
        floored,
        ln_beta,
        log_likelihood,
        log_likelihood_full,
        bic,
        samples: m,
        effective_samples: n,
        parameters: q,
    })
}

/// w = (A + ηI)⁻¹ b by Cholesky, `None` when A + ηI is numerically singular.
///
/// This does not call `skillbus_learn::lstd::solve_regularised_spd`, which returns only w:
/// nalgebra's factorisation accepts a pivot that is pure rounding (A = [[2, 2], [2, 2]] factors
/// with L₂₂ ≈ 2·10⁻⁸ and "solves"), so singularity needs the factor's pivots. A pivot with
/// L_jj² ≤ q·ε·max_i (A + ηI)_ii is rounding noise and the system is refused; for η > 0 this
/// never triggers unless η itself is below that noise level (every pivot is ≥ λ_min ≥ η).
pub fn solve_spd(mut a: DMatrix<f64>, b: &DVector<f64>, eta: f64) -> Option<Vec<f64>> {
    let q = b.len();
    if a.nrows() != q || a.ncols() != q {
        return None;
    }
    for i in 0..q {
        a[(i, i)] += eta;
    }
    let max_diag = (0..q).map(|i| a[(i, i)]).fold(0.0, f64::max);
    let noise = q as f64 * f64::EPSILON * max_diag;
    let chol = a.cholesky()?;
    let l = chol.l_dirty();
    if (0..q).any(|j| {
        let p = l[(j, j)] * l[(j, j)];
        p.is_nan() || p <= noise
    }) {
        return None;
    }
    let w = chol.solve(b);
    w.iter()
        .all(|x| x.is_finite())
        .then(|| w.iter().copied().collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::trajectory::TrajectoryStats;

    fn stats(samples: &[(&[f64], f64)], rho: f64, gamma: f64) -> Statistics {
        let q = samples[0].0.len();
        let mut t = TrajectoryStats::new(q, gamma);
        for (phi, r) in samples {
            t.push(phi, *r, rho);
        }
        let mut s = Statistics::new(q);
        s.add_trajectory(&t);
        s
    }

    #[test]
    fn constant_feature_fit_is_the_weighted_mean() {
        // φ ≡ 1, γ = 1, ρ = 1: returns 3, 2, 1 (rewards 1 each); w = mean = 2, e = 2.
        let s = stats(&[(&[1.0], 1.0), (&[1.0], 1.0), (&[1.0], 1.0)], 1.0, 1.0);
        let f = fit(&s, 0.0, SampleCount::Samples, "c").unwrap();
        assert!((f.weights[0] - 2.0).abs() < 1e-14);
        assert!((f.error - 2.0).abs() < 1e-13 && !f.floored);
        let m = 3.0f64;
        let ll = -1.5 + 1.5 * (m / 2.0).ln();
        assert!((f.log_likelihood - ll).abs() < 1e-13);
        assert!((f.bic - (ll - 0.5 * m.ln())).abs() < 1e-13);
        assert!((f.beta() - 1.5).abs() < 1e-13);
        // ρ = 1: Σ ln ρ̄ = 0.
        let full = ll - 1.5 * std::f64::consts::TAU.ln();
        assert!((f.log_likelihood_full - full).abs() < 1e-13);
    }

    #[test]
    fn effective_sample_sizes_by_hand() {
        // φ ≡ 1, rewards 1, 2, 3, γ = 1, ρ = 0.5: returns 6, 5, 3 with weights ρ̄ = 1/8, 1/4,
        // 1/2. Σρ̄ = 7/8, Σρ̄² = 21/64, Kish n = (49/64)/(21/64) = 7/3. w is the weighted
        // mean (6/8 + 5/4 + 3/2)/(7/8) = 4; e = Σ ρ̄ (R − w)² = 4/8 + 1/4 + 1/2 = 5/4.
        let s = stats(&[(&[1.0], 1.0), (&[1.0], 2.0), (&[1.0], 3.0)], 0.5, 1.0);
        let (sum, e) = (7.0 / 8.0, 1.25);
        for (count, n, big_n) in [
            (SampleCount::Samples, 3.0, 3.0),
            (SampleCount::WeightSum, sum, sum),
            (SampleCount::Kish, 7.0 / 3.0, sum),
        ] {
            let f = fit(&s, 0.0, count, "c").unwrap();
            assert!((f.weights[0] - 4.0).abs() < 1e-14);
            assert!((f.error - e).abs() < 1e-13, "{}", f.error);
            assert!((f.effective_samples - n).abs() < 1e-14, "{count}");
            let ln_beta = (big_n / e).ln();
            assert!((f.ln_beta - ln_beta).abs() < 1e-13, "{count}");
            let ll = -0.5 * n + 0.5 * n * ln_beta;
            assert!((f.log_likelihood - ll).abs() < 1e-13, "{count}");
            assert!((f.bic - (ll - 0.5 * n.ln())).abs() < 1e-13, "{count}");
        }
        // Only the literal reading carries eq. 4.5's ½ Σ ln ρ̄ = ½ ln(1/64).
        let lit = fit(&s, 0.0, SampleCount::Samples, "c").unwrap();
        let full =
            lit.log_likelihood - 1.5 * std::f64::consts::TAU.ln() + 0.5 * (1.0f64 / 64.0).ln();
        assert!((lit.log_likelihood_full - full).abs() < 1e-13);
    }

    #[test]
    fn perfect_fits_are_floored_not_infinite() {
        // Two features, two distinct states: the fit interpolates exactly.
        let s = stats(&[(&[1.0, 1.0], 1.0), (&[1.0, -1.0], 2.0)], 1.0, 1.0);
        let f = fit(&s, 0.0, SampleCount::Samples, "p").unwrap();
        assert!(f.floored, "{f:?}");
        assert!(f.bic.is_finite() && f.error > 0.0);
        // All-zero rewards: R_c = 0, every fit is perfect, the likelihood stays finite.
        let z = stats(&[(&[1.0], 0.0), (&[1.0], 0.0)], 0.95, 1.0);
        let f = fit(&z, 1e-4, SampleCount::Samples, "z").unwrap();
        assert!(f.floored && f.bic.is_finite());
    }

    #[test]
    fn singular_and_empty_are_typed_errors() {
        // Two identical feature columns and η = 0: A = ρ[[1, 1], [1, 1]].
        let s = stats(&[(&[1.0, 1.0], 1.0), (&[1.0, 1.0], 2.0)], 1.0, 1.0);
        let e = fit(&s, 0.0, SampleCount::Samples, "dup").unwrap_err();
        assert!(
            matches!(&e, SelectError::Singular { abstraction, features: 2, samples: 2, .. } if abstraction == "dup"),
            "{e}"
        );
        assert!(e.to_string().contains("singular"));
        // Regularisation makes it solvable.
        assert!(fit(&s, 1e-4, SampleCount::Samples, "dup").is_ok());
        assert!(matches!(
            fit(&Statistics::new(2), 1e-4, SampleCount::Samples, "e"),
            Err(SelectError::EmptyData(_))
        ));
        assert!(matches!(
            fit(&s, -1.0, SampleCount::Samples, "e"),
            Err(SelectError::Parameter { name: "eta", .. })
        ));
    }
}
