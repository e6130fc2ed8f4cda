//! The paired t-test for conditions run on the same seeds (common random numbers): each pair
//! of runs with the same run number and seed gives one difference of window means, and the
//! test asks whether the mean difference is above 0.

use super::summary::summarize;
use super::tdist::t_cdf;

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
    })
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
