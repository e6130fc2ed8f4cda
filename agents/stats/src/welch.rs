//! Welch's two-sample t-test (unequal variances) for comparing conditions: runs are the
//! independent samples, e.g. each run's mean return over a window of episodes.

use crate::summary::summarize;
use crate::tdist::t_cdf;

/// The result of testing "mean of `a` > mean of `b`".
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WelchTest {
    pub t: f64,
    /// Welch–Satterthwaite degrees of freedom.
    pub df: f64,
    /// One-sided p-value P(T ≥ t) for mean(a) > mean(b).
    pub p_greater: f64,
    /// Two-sided p-value.
    pub p_two_sided: f64,
}

/// Welch's t-test of `a` against `b`; every field is `NaN` when either sample has fewer than
/// two values or both variances are 0.
#[must_use]
pub fn welch(a: &[f64], b: &[f64]) -> WelchTest {
    let (sa, sb) = (summarize(a), summarize(b));
    let (va, vb) = (sa.sd * sa.sd / sa.n as f64, sb.sd * sb.sd / sb.n as f64);
    let se2 = va + vb;
    let t = (sa.mean - sb.mean) / se2.sqrt();
    let df = se2 * se2 / (va * va / (sa.n as f64 - 1.0) + vb * vb / (sb.n as f64 - 1.0));
    let cdf = t_cdf(t, df);
    WelchTest {
        t,
        df,
        p_greater: 1.0 - cdf,
        p_two_sided: 2.0 * cdf.min(1.0 - cdf),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn by_hand() {
        // a: mean 3, variance 2.5 (n 5); b: mean 1, variance 4/3 (n 4).
        // se² = 2.5/5 + (4/3)/4, t = 2/se, df = se⁴ / ((0.5)²/4 + (1/3)²/3).
        let a = [1.0, 2.0, 3.0, 4.0, 5.0];
        let b = [0.0, 2.0, 0.0, 2.0];
        let w = welch(&a, &b);
        let se2: f64 = 0.5 + (4.0 / 3.0) / 4.0;
        assert!((w.t - 2.0 / se2.sqrt()).abs() < 1e-12);
        let df = se2 * se2 / (0.25 / 4.0 + (1.0f64 / 3.0).powi(2) / 3.0);
        assert!((w.df - df).abs() < 1e-9);
        assert!((w.p_greater - (1.0 - t_cdf(w.t, df))).abs() < 1e-12);
        assert!((w.p_two_sided - 2.0 * w.p_greater).abs() < 1e-12);
        assert!(w.p_greater < 0.05 && w.p_greater > 0.01, "{w:?}");
        // Symmetric: swapping the samples flips t.
        let s = welch(&b, &a);
        assert!((s.t + w.t).abs() < 1e-12);
        assert!((s.p_greater - (1.0 - w.p_greater)).abs() < 1e-12);
        assert!(welch(&[1.0], &b).t.is_nan());
    }
}
