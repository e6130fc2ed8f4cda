//! The Brown–Forsythe test of spread for two conditions: Welch's test over each sample's
//! absolute deviations from its own median, so one condition is "more consistent" than another
//! when its runs lie closer to their median. Less swayed by a few far-out runs (episodes capped
//! at the step limit) than a test of variances.

use crate::summary::median;
use crate::welch::{WelchTest, welch};

/// Tests "`a` has the smaller spread": Welch's test of `b`'s absolute deviations from its
/// median against `a`'s, so `p_greater` is the one-sided p-value for spread(b) > spread(a).
/// Every field is `NaN` when either sample has fewer than two values.
#[must_use]
pub fn smaller_spread(a: &[f64], b: &[f64]) -> WelchTest {
    welch(&deviations(b), &deviations(a))
}

/// |x − median| for every x.
fn deviations(x: &[f64]) -> Vec<f64> {
    let m = median(x);
    x.iter().map(|v| (v - m).abs()).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn deviations_from_the_median_by_hand() {
        assert_eq!(deviations(&[3.0, 1.0, 10.0]), vec![0.0, 2.0, 7.0]);
        assert_eq!(deviations(&[4.0, 1.0, 2.0, 3.0]), vec![1.5, 1.5, 0.5, 0.5]);
        assert!(deviations(&[]).is_empty());
    }

    #[test]
    fn a_tight_sample_against_a_wide_one() {
        // Same centre, ten times the spread: significant one way, not the other.
        let tight: Vec<f64> = (0..40).map(|i| 100.0 + f64::from(i % 5)).collect();
        let wide: Vec<f64> = (0..40).map(|i| 100.0 + 10.0 * f64::from(i % 5)).collect();
        let t = smaller_spread(&tight, &wide);
        assert!(t.p_greater < 1e-6, "{t:?}");
        assert!(smaller_spread(&wide, &tight).p_greater > 0.99);
        // A shift alone changes nothing.
        let shifted: Vec<f64> = tight.iter().map(|x| x + 1000.0).collect();
        let s = smaller_spread(&tight, &shifted);
        assert!(s.t.is_nan() || (s.p_greater - 0.5).abs() < 1e-9, "{s:?}");
        assert!(smaller_spread(&[1.0], &wide).t.is_nan());
    }

    proptest! {
        /// The test sees spread only: shifting either sample, or scaling both by the same
        /// positive factor, leaves it unchanged; swapping the samples mirrors the p-value.
        #[test]
        fn spread_only(
            a in prop::collection::vec(-1e4f64..1e4, 3..30),
            b in prop::collection::vec(-1e4f64..1e4, 3..30),
            shift in -1e4f64..1e4,
            scale in 0.1f64..10.0,
        ) {
            let t = smaller_spread(&a, &b);
            prop_assume!(t.t.is_finite());
            let moved: Vec<f64> = b.iter().map(|x| x + shift).collect();
            prop_assert!((smaller_spread(&a, &moved).t - t.t).abs() < 1e-6 * (1.0 + t.t.abs()));
            let (sa, sb): (Vec<f64>, Vec<f64>) = (
                a.iter().map(|x| x * scale).collect(),
                b.iter().map(|x| x * scale).collect(),
            );
            prop_assert!((smaller_spread(&sa, &sb).t - t.t).abs() < 1e-6 * (1.0 + t.t.abs()));
            let back = smaller_spread(&b, &a);
            prop_assert!((back.p_greater - (1.0 - t.p_greater)).abs() < 1e-9);
        }
    }
}
