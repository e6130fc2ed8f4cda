//! Paired tests for conditions run on the same seeds (common random numbers): each pair of runs
//! with the same run number and seed gives one difference of window means. The t-test asks
//! whether the mean difference is above 0; Wilcoxon's signed-rank test asks whether the
//! differences lean positive, which a few large ones cannot decide alone.

use crate::summary::summarize;
use crate::tdist::t_cdf;

/// The result of testing "mean of `a − b` > 0" over paired samples.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairedTest {
    /// Pairs.
    pub n: usize,
    /// Mean and standard deviation of the differences.
    pub mean_diff: f64,
    pub sd_diff: f64,
    pub t: f64,
    /// One-sided p-value P(T ≥ t), n − 1 degrees of freedom.
    pub p_greater: f64,
    /// One-sided p-value of Wilcoxon's signed-rank test for differences above 0 (normal
    /// approximation with tie and continuity corrections; zero differences dropped), `None`
    /// with fewer than 10 non-zero differences.
    pub signed_rank_p_greater: Option<f64>,
}

/// The paired t-test over `pairs` of (a, b) values; `None` with fewer than two pairs or when
/// every difference is the same (the test is undefined).
#[must_use]
pub fn paired(pairs: &[(f64, f64)]) -> Option<PairedTest> {
    let d: Vec<f64> = pairs.iter().map(|(a, b)| a - b).collect();
    let s = summarize(&d);
    if s.n < 2 || s.sd.is_nan() || s.sd == 0.0 {
        return None;
    }
    let t = s.mean / (s.sd / (s.n as f64).sqrt());
    Some(PairedTest {
        n: s.n,
        mean_diff: s.mean,
        sd_diff: s.sd,
        t,
        p_greater: 1.0 - t_cdf(t, s.n as f64 - 1.0),
        signed_rank_p_greater: signed_rank(&d),
    })
}

/// Wilcoxon's signed-rank test of `d` > 0: W⁺ is the sum of the ranks of |d| (ties averaged)
/// over the positive differences, against mean n(n+1)/4 and variance
/// n(n+1)(2n+1)/24 − Σ(t³ − t)/48 over tie groups of size t.
fn signed_rank(d: &[f64]) -> Option<f64> {
    let mut abs: Vec<(f64, bool)> = d
        .iter()
        .filter(|x| **x != 0.0)
        .map(|x| (x.abs(), *x > 0.0))
        .collect();
    let n = abs.len();
    if n < 10 {
        return None;
    }
    abs.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (mut w_plus, mut ties, mut i) = (0.0, 0.0, 0);
    while i < n {
        let j = (i..n)
            .take_while(|&j| abs[j].0 == abs[i].0)
            .last()
            .unwrap_or(i);
        let rank = (i + j) as f64 / 2.0 + 1.0;
        w_plus += rank * abs[i..=j].iter().filter(|x| x.1).count() as f64;
        let t = (j - i + 1) as f64;
        ties += t * t * t - t;
        i = j + 1;
    }
    let n = n as f64;
    let mean = n * (n + 1.0) / 4.0;
    let var = n * (n + 1.0) * (2.0 * n + 1.0) / 24.0 - ties / 48.0;
    let z = (w_plus - mean - 0.5) / var.sqrt();
    // The standard normal as Student's t with 10⁶ degrees of freedom (within 10⁻⁶ of it).
    Some(1.0 - t_cdf(z, 1e6))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn by_hand() {
        // Differences 1, 2, 3, 4, 5 + noise-free shift: mean 3, sd √2.5, t = 3 / (√2.5 / √5).
        let pairs: Vec<(f64, f64)> = (1..=5).map(|i| (10.0 + f64::from(i), 10.0)).collect();
        let p = paired(&pairs).unwrap();
        assert_eq!(p.n, 5);
        assert!((p.mean_diff - 3.0).abs() < 1e-12);
        let t = 3.0 / (2.5f64.sqrt() / 5f64.sqrt());
        assert!((p.t - t).abs() < 1e-12);
        assert!((p.p_greater - (1.0 - t_cdf(t, 4.0))).abs() < 1e-15);
        assert!(p.p_greater < 0.01, "{p:?}");
        assert!(paired(&pairs[..1]).is_none());
        assert!(
            paired(&[(1.0, 0.0), (2.0, 1.0)]).is_none(),
            "constant difference"
        );
    }

    #[test]
    fn the_signed_rank_test_counts_signs_and_ranks_not_sizes() {
        // 12 differences: ranks 1–12; the positive ones hold ranks 3..=12, W⁺ = 75.
        let d: Vec<f64> = [
            -1.0, -2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0, 11.0, 12.0,
        ]
        .to_vec();
        let (n, w) = (12.0f64, 75.0f64);
        let z = (w - n * (n + 1.0) / 4.0 - 0.5) / (n * (n + 1.0) * (2.0 * n + 1.0) / 24.0).sqrt();
        let p = signed_rank(&d).unwrap();
        assert!((p - (1.0 - t_cdf(z, 1e6))).abs() < 1e-12, "{p}");
        assert!(p < 0.01, "{p}");
        // A few huge gains among mostly small losses: the t-test says yes, the ranks say no.
        let mut pairs: Vec<(f64, f64)> =
            (0..40).map(|i| (-1.0 - f64::from(i) * 0.01, 0.0)).collect();
        pairs.extend((0..4).map(|_| (1000.0, 0.0)));
        let t = paired(&pairs).unwrap();
        assert!(t.p_greater < 0.05, "{t:?}");
        assert!(t.signed_rank_p_greater.unwrap() > 0.5, "{t:?}");
        // Ties share their mean rank; zeros are dropped; too few differences give no test.
        let tied = [0.0, 2.0, 2.0, -2.0, 5.0, 5.0, 5.0, 6.0, 7.0, 8.0, 9.0];
        assert!(signed_rank(&tied).unwrap() < 0.05);
        assert!(signed_rank(&tied[..10]).is_none());
    }

    #[test]
    fn pairing_removes_what_both_runs_share() {
        // A shared run-to-run spread far larger than a consistent lead of 1: unpaired it is
        // lost, paired it is found.
        let pairs: Vec<(f64, f64)> = (0..20)
            .map(|i| {
                let luck = f64::from(i * 37 % 20) * 100.0;
                let wobble = if i % 2 == 0 { 0.3 } else { -0.3 };
                (luck + 1.0 + wobble, luck)
            })
            .collect();
        let (a, b): (Vec<f64>, Vec<f64>) = pairs.iter().copied().unzip();
        assert!(super::super::welch::welch(&a, &b).p_greater > 0.4);
        assert!(paired(&pairs).unwrap().p_greater < 1e-10);
    }
}
