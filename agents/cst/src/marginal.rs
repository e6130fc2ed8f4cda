//! The segment log marginal likelihood log P(j, t, q) of DESIGN §5 (the self-consistent form of
//! seed eq. 5.3), from a segment's sufficient statistics, by a Cholesky factorisation:
//!
//! ```text
//! L Lᵀ = A + δ⁻²I,  Y = ΣR² − ‖L⁻¹b‖²
//! log P = −(n/2) ln π − m ln δ − Σ ln L_ii + (v/2) ln u − ((n+v)/2) ln(u + Y)
//!         + lnΓ((n+v)/2) − lnΓ(v/2)
//! ```
//!
//! This is y ~ N(0, σ²(I + δ²ΦΦᵀ)) integrated over σ² ~ InvGamma(v/2, u/2): the matrix
//! determinant lemma gives |I + δ²ΦΦᵀ| = δ^{2m} |A + δ⁻²I| and Woodbury gives
//! yᵀ(I + δ²ΦΦᵀ)⁻¹y = Y. The tests check it against that n×n form directly.

use nalgebra::{Cholesky, DMatrix, DVector};

use crate::error::CstError;
use crate::prior::NoisePrior;
use crate::stats::SegmentStats;

const LN_PI: f64 = 1.144_729_885_849_400_2;

/// Reusable buffers for [`log_marginal`], so evaluating it does not allocate.
#[derive(Debug, Clone, Default)]
pub struct Workspace {
    mat: DMatrix<f64>,
    vec: DVector<f64>,
}

impl Workspace {
    pub fn new() -> Workspace {
        Workspace::default()
    }
}

/// log P of a segment with statistics `stats` under `prior`.
///
/// # Errors
/// [`CstError::Factorisation`] when A + δ⁻²I is not numerically positive definite (non-finite
/// statistics, or δ so large that δ⁻² vanishes against a singular A).
pub fn log_marginal(
    stats: &SegmentStats,
    prior: &NoisePrior,
    ws: &mut Workspace,
) -> Result<f64, CstError> {
    log_marginal_parts(
        stats.a_lower(),
        stats.b(),
        stats.sum_r2(),
        stats.points(),
        prior,
        ws,
    )
}

/// log P from raw statistics: `a` (only its lower triangle is read), `b`, ΣR² and n. Used for
/// the merge test's combined and block-diagonal statistics (seed eq. 5.6, 5.7).
///
/// # Errors
/// As [`log_marginal`].
pub fn log_marginal_parts(
    a: &DMatrix<f64>,
    b: &DVector<f64>,
    sum_r2: f64,
    n: u64,
    prior: &NoisePrior,
    ws: &mut Workspace,
) -> Result<f64, CstError> {
    let m = b.len();
    let l = factor(a, prior, ws).ok_or(CstError::Factorisation {
        features: m,
        points: n,
    })?;
    let half_ln_det: f64 = (0..m).map(|i| l[(i, i)].ln()).sum();
    if ws.vec.len() != m {
        ws.vec = DVector::zeros(m);
    }
    ws.vec.copy_from(b);
    let solved = l.solve_lower_triangular_mut(&mut ws.vec);
    let fit = ws.vec.norm_squared();
    ws.mat = l;
    if !solved || !half_ln_det.is_finite() || !fit.is_finite() {
        return Err(CstError::Factorisation {
            features: m,
            points: n,
        });
    }
    // Y ≥ 0 exactly (it is yᵀ(I + δ²ΦΦᵀ)⁻¹y); rounding can leave it a hair below.
    let y = (sum_r2 - fit).max(0.0);
    let nf = n as f64;
    let half_nv = 0.5 * (nf + prior.v());
    Ok(
        -0.5 * nf * LN_PI - m as f64 * prior.ln_delta() - half_ln_det + prior.constant()
            - half_nv * (prior.u() + y).ln()
            + libm::lgamma(half_nv),
    )
}

/// The posterior mean of the weights, (A + δ⁻²I)⁻¹ b: the segment's least-squares value fit
/// (a ridge-regularised Monte Carlo fit, seed §5.2.1).
///
/// # Errors
/// As [`log_marginal`].
pub fn posterior_mean(stats: &SegmentStats, prior: &NoisePrior) -> Result<DVector<f64>, CstError> {
    let mut ws = Workspace::new();
    let err = CstError::Factorisation {
        features: stats.features(),
        points: stats.points(),
    };
    let l = factor(stats.a_lower(), prior, &mut ws).ok_or(err.clone())?;
    let mut w = stats.b().clone();
    if !l.solve_lower_triangular_mut(&mut w) || !l.tr_solve_lower_triangular_mut(&mut w) {
        return Err(err);
    }
    Ok(w)
}

/// The Cholesky factor L of A + δ⁻²I (its upper triangle is garbage), built in the
/// workspace's matrix; `None` if the factorisation fails.
fn factor(a: &DMatrix<f64>, prior: &NoisePrior, ws: &mut Workspace) -> Option<DMatrix<f64>> {
    let m = a.nrows();
    let mut mat = std::mem::take(&mut ws.mat);
    if mat.shape() != (m, m) {
        mat = DMatrix::zeros(m, m);
    }
    mat.copy_from(a);
    for i in 0..m {
        mat[(i, i)] += prior.inv_delta2();
    }
    Cholesky::new(mat).map(Cholesky::unpack_dirty)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use rand::{Rng, SeedableRng};

    /// log of the multivariate Student t that y follows: ν = v, Σ = (u/v)(I + δ²ΦΦᵀ) (n × n,
    /// determinant and inverse by LU), valid for v > 0.
    fn student_t(phis: &DMatrix<f64>, y: &DVector<f64>, u: f64, v: f64, delta: f64) -> f64 {
        let n = y.len();
        let s = (DMatrix::identity(n, n) + phis * phis.transpose() * (delta * delta)) * (u / v);
        let lu = s.clone().lu();
        let quad = y.dot(&lu.solve(y).unwrap());
        let nf = n as f64;
        libm::lgamma(0.5 * (v + nf))
            - libm::lgamma(0.5 * v)
            - 0.5 * nf * (v * LN_PI.exp()).ln()
            - 0.5 * lu.determinant().ln()
            - 0.5 * (v + nf) * (1.0 + quad / v).ln()
    }

    fn stats_of(phis: &DMatrix<f64>, y: &DVector<f64>) -> SegmentStats {
        let mut s = SegmentStats::new(phis.ncols(), 0.0);
        for i in 0..y.len() {
            let row: Vec<f64> = phis.row(i).iter().copied().collect();
            s.push(&row, y[i]);
        }
        s
    }

    #[test]
    fn matches_the_multivariate_t_over_n_points() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let mut ws = Workspace::new();
        for case in 0..50 {
            let n = rng.random_range(1..12);
            let m = rng.random_range(1..5);
            let phis = DMatrix::from_fn(n, m, |_, _| rng.random_range(-1.0..1.0));
            let y = DVector::from_fn(n, |_, _| rng.random_range(-3.0..3.0));
            let (u, v, delta) = (
                rng.random_range(0.1..5.0),
                rng.random_range(0.2..6.0),
                rng.random_range(0.1..10.0),
            );
            let prior = NoisePrior::new(u, v, delta).unwrap();
            let got = log_marginal(&stats_of(&phis, &y), &prior, &mut ws).unwrap();
            let want = student_t(&phis, &y, u, v, delta);
            assert!(
                (got - want).abs() < 1e-9 * want.abs().max(1.0),
                "case {case}: {got} vs {want}"
            );
        }
    }

    /// ∫ N(y; 0, σ²(I + δ²ΦΦᵀ)) InvGamma(σ²; v/2, u/2) dσ² by the midpoint rule in log σ².
    #[test]
    fn matches_numeric_integration_over_the_noise_variance() {
        let phis = DMatrix::from_row_slice(3, 2, &[1.0, 0.2, 1.0, -0.5, 1.0, 0.9]);
        let y = DVector::from_column_slice(&[0.3, -1.2, 2.0]);
        let (u, v, delta): (f64, f64, f64) = (2.0, 3.0, 1.5);
        let c = DMatrix::identity(3, 3) + &phis * phis.transpose() * (delta * delta);
        let (det, quad): (f64, f64) = (c.determinant(), y.dot(&c.clone().lu().solve(&y).unwrap()));
        let ln_ig = |s2: f64| {
            0.5 * v * (0.5 * u).ln()
                - libm::lgamma(0.5 * v)
                - (0.5 * v + 1.0) * s2.ln()
                - 0.5 * u / s2
        };
        let ln_gauss = |s2: f64| {
            -1.5 * (2.0 * std::f64::consts::PI * s2).ln() - 0.5 * det.ln() - 0.5 * quad / s2
        };
        let (lo, hi, k) = (-20.0f64, 20.0f64, 400_000);
        let h = (hi - lo) / k as f64;
        let total: f64 = (0..k)
            .map(|i| {
                let ls = lo + (i as f64 + 0.5) * h;
                let s2 = ls.exp();
                (ln_ig(s2) + ln_gauss(s2)).exp() * s2 * h
            })
            .sum();
        let prior = NoisePrior::new(u, v, delta).unwrap();
        let got = log_marginal(&stats_of(&phis, &y), &prior, &mut Workspace::new()).unwrap();
        assert!((got - total.ln()).abs() < 1e-8, "{got} vs {}", total.ln());
    }

    #[test]
    fn a_failed_factorisation_is_a_typed_error() {
        let prior = NoisePrior::new(1.0, 1.0, 1.0).unwrap();
        let mut ws = Workspace::new();
        let a = DMatrix::from_element(2, 2, f64::NAN);
        let b = DVector::zeros(2);
        let err = log_marginal_parts(&a, &b, 1.0, 3, &prior, &mut ws).unwrap_err();
        assert_eq!(
            err,
            CstError::Factorisation {
                features: 2,
                points: 3
            }
        );
        let negative = -DMatrix::<f64>::identity(2, 2) * 4.0;
        assert!(log_marginal_parts(&negative, &b, 1.0, 3, &prior, &mut ws).is_err());
        // The workspace is still usable afterwards.
        let ok = log_marginal_parts(&DMatrix::identity(2, 2), &b, 1.0, 3, &prior, &mut ws);
        assert!(ok.unwrap().is_finite());
    }

    #[test]
    fn posterior_mean_recovers_a_noise_free_line() {
        let mut s = SegmentStats::new(2, 0.0);
        for i in 0..20 {
            let x = f64::from(i) / 20.0;
            s.push(&[1.0, x], 0.5 - 2.0 * x);
        }
        let prior = NoisePrior::new(1.0, 1.0, 1e4).unwrap();
        let w = posterior_mean(&s, &prior).unwrap();
        assert!(
            (w[0] - 0.5).abs() < 1e-6 && (w[1] + 2.0).abs() < 1e-6,
            "{w}"
        );
    }
}
