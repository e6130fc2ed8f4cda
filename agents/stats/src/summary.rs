//! Per-episode summary statistics across runs: mean, sample standard deviation and the
//! half-width of the 95 % confidence interval of the mean (Student t).

use crate::tdist::t_quantile;

/// Summary of one sample (one condition, one episode, across runs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stats {
    pub n: usize,
    pub mean: f64,
    /// Sample standard deviation (divisor n − 1); `NaN` when n < 2.
    pub sd: f64,
    /// Half-width of the 95 % confidence interval of the mean,
    /// `t_{0.975, n−1} · sd / √n`; `NaN` when n < 2.
    pub ci95: f64,
}

/// Mean, standard deviation and 95 % confidence half-width of `values` (two passes; a
/// non-finite value makes every statistic non-finite, as data).
#[must_use]
pub fn summarize(values: &[f64]) -> Stats {
    let n = values.len();
    if n == 0 {
        return Stats {
            n,
            mean: f64::NAN,
            sd: f64::NAN,
            ci95: f64::NAN,
        };
    }
    let nf = n as f64;
    let mean = values.iter().sum::<f64>() / nf;
    if n < 2 {
        return Stats {
            n,
            mean,
            sd: f64::NAN,
            ci95: f64::NAN,
        };
    }
    let ss: f64 = values.iter().map(|v| (v - mean) * (v - mean)).sum();
    let sd = (ss / (nf - 1.0)).sqrt();
    let ci95 = t_quantile(0.975, nf - 1.0) * sd / nf.sqrt();
    Stats { n, mean, sd, ci95 }
}

/// The median of `values` (the mean of the middle two for an even count); `NaN` when empty.
#[must_use]
pub fn median(values: &[f64]) -> f64 {
    let mut s = values.to_vec();
    s.sort_by(f64::total_cmp);
    let n = s.len();
    match n {
        0 => f64::NAN,
        _ if n % 2 == 1 => s[n / 2],
        _ => 0.5 * (s[n / 2 - 1] + s[n / 2]),
    }
}

/// One row of `summary.csv`: the statistics of one condition's returns at one episode.
#[derive(Debug, Clone, PartialEq)]
pub struct SummaryRow {
    pub condition: String,
    /// Episode index, from 0.
    pub episode: u64,
    pub n: usize,
    pub mean: f64,
    pub sd: f64,
    pub ci95: f64,
}

impl SummaryRow {
    /// A row from its statistics.
    #[must_use]
    pub fn new(condition: &str, episode: u64, stats: Stats) -> Self {
        Self {
            condition: condition.to_owned(),
            episode,
            n: stats.n,
            mean: stats.mean,
            sd: stats.sd,
            ci95: stats.ci95,
        }
    }

    /// Lower end of the 95 % confidence interval.
    #[must_use]
    pub fn lo(&self) -> f64 {
        self.mean - self.ci95
    }

    /// Upper end of the 95 % confidence interval.
    #[must_use]
    pub fn hi(&self) -> f64 {
        self.mean + self.ci95
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_by_hand() {
        assert_eq!(median(&[3.0, 1.0, 10.0]), 3.0);
        assert_eq!(median(&[4.0, 1.0, 2.0, 3.0]), 2.5);
        assert!(median(&[]).is_nan());
    }

    #[test]
    fn hand_computed_example() {
        // 1, 2, 3, 4: mean 2.5, ss = 5, sd = √(5/3), t_{0.975,3} = 3.182446305.
        let s = summarize(&[1.0, 2.0, 3.0, 4.0]);
        assert_eq!(s.n, 4);
        assert!((s.mean - 2.5).abs() < 1e-15);
        assert!((s.sd - (5.0_f64 / 3.0).sqrt()).abs() < 1e-15);
        let want = 3.182_446_305 * (5.0_f64 / 3.0).sqrt() / 2.0;
        assert!((s.ci95 - want).abs() < 1e-8, "{} vs {want}", s.ci95);
    }

    #[test]
    fn ten_runs_use_t_with_nine_degrees_of_freedom() {
        let v: Vec<f64> = (0..10).map(f64::from).collect();
        let s = summarize(&v);
        let sd = (82.5_f64 / 9.0).sqrt();
        assert!((s.sd - sd).abs() < 1e-12);
        assert!((s.ci95 - 2.262_157_163 * sd / 10.0_f64.sqrt()).abs() < 1e-8);
    }

    #[test]
    fn constant_sample_has_zero_width() {
        let s = summarize(&[-3.0; 5]);
        assert_eq!((s.mean, s.sd, s.ci95), (-3.0, 0.0, 0.0));
    }

    #[test]
    fn too_few_values() {
        let one = summarize(&[7.0]);
        assert_eq!((one.n, one.mean), (1, 7.0));
        assert!(one.sd.is_nan() && one.ci95.is_nan());
        let none = summarize(&[]);
        assert_eq!(none.n, 0);
        assert!(none.mean.is_nan());
    }

    #[test]
    fn non_finite_values_propagate() {
        assert!(summarize(&[1.0, f64::NAN]).mean.is_nan());
        assert!(summarize(&[1.0, f64::NEG_INFINITY]).mean.is_infinite());
    }
}
