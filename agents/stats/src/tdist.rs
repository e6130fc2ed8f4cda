//! Student's t distribution: CDF and quantile, for confidence intervals over few runs.
//!
//! The CDF is the regularized incomplete beta function,
//! `P(T > t) = ½ I_x(ν/2, ½)` with `x = ν / (ν + t²)` for `t > 0`, evaluated by its continued
//! fraction (modified Lentz; Numerical Recipes §6.4) with a Lanczos log-gamma; the quantile
//! inverts the CDF by bisection to full double precision. Accurate to about 1e-12 relative for
//! 0 < ν ≤ 10⁶; no table, no normal approximation.

/// Lanczos coefficients (g = 7, n = 9).
const LANCZOS: [f64; 9] = [
    0.999_999_999_999_809_9,
    676.520_368_121_885_1,
    -1_259.139_216_722_402_8,
    771.323_428_777_653_1,
    -176.615_029_162_140_6,
    12.507_343_278_686_905,
    -0.138_571_095_265_720_12,
    9.984_369_578_019_572e-6,
    1.505_632_735_149_311_6e-7,
];

/// ln Γ(x) for x > 0.
fn ln_gamma(x: f64) -> f64 {
    if x < 0.5 {
        // Reflection: Γ(x) Γ(1 − x) = π / sin(πx).
        return (std::f64::consts::PI / (std::f64::consts::PI * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let mut a = LANCZOS[0];
    let t = x + 7.5;
    for (i, c) in LANCZOS.iter().enumerate().skip(1) {
        a += c / (x + i as f64);
    }
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + a.ln()
}

/// Continued fraction of the incomplete beta function (Numerical Recipes `betacf`).
fn beta_cf(a: f64, b: f64, x: f64) -> f64 {
    const MAX_ITER: u32 = 20_000;
    const EPS: f64 = 1e-16;
    const TINY: f64 = 1e-300;
    let guard = |v: f64| if v.abs() < TINY { TINY } else { v };
    let (qab, qap, qam) = (a + b, a + 1.0, a - 1.0);
    let mut c = 1.0;
    let mut d = 1.0 / guard(1.0 - qab * x / qap);
    let mut h = d;
    for m in 1..=MAX_ITER {
        let m = f64::from(m);
        let m2 = 2.0 * m;
        let aa = m * (b - m) * x / ((qam + m2) * (a + m2));
        d = 1.0 / guard(1.0 + aa * d);
        c = guard(1.0 + aa / c);
        h *= d * c;
        let aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
        d = 1.0 / guard(1.0 + aa * d);
        c = guard(1.0 + aa / c);
        let del = d * c;
        h *= del;
        if (del - 1.0).abs() < EPS {
            break;
        }
    }
    h
}

/// The regularized incomplete beta function I_x(a, b), given x and y = 1 − x (passed
/// separately so that neither loses precision).
fn inc_beta(a: f64, b: f64, x: f64, y: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if y <= 0.0 {
        return 1.0;
    }
    let ln_front = ln_gamma(a + b) - ln_gamma(a) - ln_gamma(b) + a * x.ln() + b * y.ln();
    if x < (a + 1.0) / (a + b + 2.0) {
        ln_front.exp() * beta_cf(a, b, x) / a
    } else {
        1.0 - ln_front.exp() * beta_cf(b, a, y) / b
    }
}

/// P(T > t) for t ≥ 0.
fn upper_tail(t: f64, df: f64) -> f64 {
    let r = t * t / df;
    if r.is_infinite() {
        return 0.0;
    }
    0.5 * inc_beta(df / 2.0, 0.5, 1.0 / (1.0 + r), r / (1.0 + r))
}

/// The CDF P(T ≤ t) of Student's t with `df` degrees of freedom (`NaN` for `df ≤ 0` or NaN input).
#[must_use]
pub fn t_cdf(t: f64, df: f64) -> f64 {
    if t.is_nan() || df.is_nan() || df <= 0.0 {
        return f64::NAN;
    }
    let tail = upper_tail(t.abs(), df);
    if t > 0.0 { 1.0 - tail } else { tail }
}

/// The quantile (inverse CDF) of Student's t with `df` degrees of freedom: the `t` with
/// P(T ≤ t) = `p`. `t_quantile(0.975, n − 1)` is the 95 % two-sided confidence multiplier
/// for a mean of `n` samples. Returns ±∞ at p = 0 or 1 and `NaN` for p outside [0, 1] or
/// `df ≤ 0`.
#[must_use]
pub fn t_quantile(p: f64, df: f64) -> f64 {
    if p.is_nan() || df.is_nan() || df <= 0.0 || !(0.0..=1.0).contains(&p) {
        return f64::NAN;
    }
    if p == 0.0 {
        return f64::NEG_INFINITY;
    }
    if p == 1.0 {
        return f64::INFINITY;
    }
    if p == 0.5 {
        return 0.0;
    }
    let q = p.min(1.0 - p);
    // Bracket the root of upper_tail(t) = q (upper_tail decreases from ½ at 0 to 0 at ∞).
    let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
    while upper_tail(hi, df) > q && hi < 1e300 {
        lo = hi;
        hi *= 2.0;
    }
    for _ in 0..2_000 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi || hi - lo <= 1e-15 * hi {
            break;
        }
        if upper_tail(mid, df) > q {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let t = 0.5 * (lo + hi);
    if p > 0.5 { t } else { -t }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(got: f64, want: f64, tol: f64) {
        assert!(
            (got - want).abs() <= tol * want.abs().max(1.0),
            "got {got}, want {want}"
        );
    }

    #[test]
    fn ln_gamma_known_values() {
        close(ln_gamma(1.0), 0.0, 1e-14);
        close(ln_gamma(0.5), std::f64::consts::PI.sqrt().ln(), 1e-14);
        close(ln_gamma(10.0), 362_880.0_f64.ln(), 1e-14);
        close(ln_gamma(0.1), 2.252_712_651_734_206, 1e-13);
    }

    #[test]
    fn textbook_table_values() {
        // Two-sided 95 % (p = 0.975) critical values, as printed in t tables (3 decimals).
        let table = [
            (1.0, 12.706),
            (2.0, 4.303),
            (3.0, 3.182),
            (4.0, 2.776),
            (5.0, 2.571),
            (9.0, 2.262),
            (10.0, 2.228),
            (19.0, 2.093),
            (29.0, 2.045),
            (30.0, 2.042),
            (60.0, 2.000),
            (120.0, 1.980),
        ];
        for (df, want) in table {
            let got = t_quantile(0.975, df);
            assert!((got - want).abs() < 5e-4, "df {df}: got {got}, want {want}");
        }
        assert!((t_quantile(0.995, 5.0) - 4.032).abs() < 5e-4);
        assert!((t_quantile(0.95, 10.0) - 1.812).abs() < 5e-4);
        assert!((t_quantile(0.9995, 1.0) - 636.619).abs() < 5e-3);
    }

    #[test]
    fn high_precision_values() {
        // Reference values to 9 digits (R: qt(0.975, df)).
        close(t_quantile(0.975, 9.0), 2.262_157_163, 1e-9);
        close(t_quantile(0.975, 29.0), 2.045_229_642, 1e-9);
        close(t_quantile(0.975, 1000.0), 1.962_339_081, 1e-9);
    }

    #[test]
    fn closed_forms_for_one_and_two_degrees_of_freedom() {
        for p in [1e-6, 0.01, 0.1, 0.3, 0.6, 0.9, 0.975, 0.999_999] {
            // df = 1 is the Cauchy distribution; df = 2 has t = (2p − 1) / √(2p(1 − p)).
            close(
                t_quantile(p, 1.0),
                (std::f64::consts::PI * (p - 0.5)).tan(),
                1e-10,
            );
            close(
                t_quantile(p, 2.0),
                (2.0 * p - 1.0) / (2.0 * p * (1.0 - p)).sqrt(),
                1e-10,
            );
        }
    }

    #[test]
    fn approaches_the_normal_quantile() {
        close(t_quantile(0.975, 1e6), 1.959_963_985, 1e-5);
        let mut last = f64::INFINITY;
        for df in 1..200 {
            let t = t_quantile(0.975, f64::from(df));
            assert!(t < last && t > 1.959_96, "df {df}: {t}");
            last = t;
        }
    }

    #[test]
    fn cdf_inverts_quantile_and_is_symmetric() {
        for df in [0.5, 1.0, 3.0, 7.5, 40.0, 500.0] {
            for p in [0.001, 0.05, 0.25, 0.5, 0.8, 0.975] {
                close(t_cdf(t_quantile(p, df), df), p, 1e-11);
                close(t_quantile(1.0 - p, df), -t_quantile(p, df), 1e-11);
            }
        }
        close(t_cdf(0.0, 4.0), 0.5, 1e-15);
    }

    #[test]
    fn degenerate_inputs() {
        assert!(t_quantile(0.975, 0.0).is_nan());
        assert!(t_quantile(1.5, 3.0).is_nan());
        assert!(t_quantile(f64::NAN, 3.0).is_nan());
        assert_eq!(t_quantile(1.0, 3.0), f64::INFINITY);
        assert_eq!(t_quantile(0.0, 3.0), f64::NEG_INFINITY);
        assert!(t_cdf(1.0, -1.0).is_nan());
        assert_eq!(t_cdf(f64::INFINITY, 3.0), 1.0);
    }
}
