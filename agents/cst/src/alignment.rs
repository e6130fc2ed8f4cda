//! The alignment bias of seed §5.2.2 for segmenting a second trajectory: a mixture of
//! isotropic Gaussians centred at the states where earlier changepoints occurred; its log
//! density at a state is the `changepoint_log_bias` of [`crate::StepControl`].

use crate::error::{CstError, check_positive};
use crate::segment::Segment;

/// An equal-weight mixture of N(c_k, s²I) over the changepoint states c_k.
#[derive(Debug, Clone, PartialEq)]
pub struct AlignmentBias {
    centers: Vec<Vec<f64>>,
    variance: f64,
}

impl AlignmentBias {
    /// # Errors
    /// A variance that is not finite and positive, centres of different dimensions or with
    /// non-finite values.
    pub fn new(centers: Vec<Vec<f64>>, variance: f64) -> Result<AlignmentBias, CstError> {
        check_positive("variance", variance)?;
        if let Some(first) = centers.first()
            && let Some(bad) = centers.iter().find(|c| c.len() != first.len())
        {
            return Err(CstError::Dimension {
                what: "changepoint state",
                got: bad.len(),
                expected: first.len(),
            });
        }
        if centers.iter().flatten().any(|x| !x.is_finite()) {
            return Err(CstError::NonFinite {
                what: "changepoint state",
            });
        }
        Ok(AlignmentBias { centers, variance })
    }

    /// Centred at the first state of every segment but the first (the changepoints of an
    /// earlier segmentation).
    ///
    /// # Errors
    /// As [`AlignmentBias::new`].
    pub fn from_segments(segments: &[Segment], variance: f64) -> Result<AlignmentBias, CstError> {
        let centers = segments
            .iter()
            .skip(1)
            .map(|s| s.start_state.clone())
            .collect();
        AlignmentBias::new(centers, variance)
    }

    pub fn centers(&self) -> &[Vec<f64>] {
        &self.centers
    }

    /// ln of the mixture density at `state` (0 without centres: no bias). The caller passes
    /// states of the centres' dimension.
    pub fn log_density(&self, state: &[f64]) -> f64 {
        if self.centers.is_empty() {
            return 0.0;
        }
        let d = state.len() as f64;
        let norm = -0.5 * d * (std::f64::consts::TAU * self.variance).ln();
        let terms: Vec<f64> = self
            .centers
            .iter()
            .map(|c| {
                let d2: f64 = c.iter().zip(state).map(|(a, b)| (a - b) * (a - b)).sum();
                norm - 0.5 * d2 / self.variance
            })
            .collect();
        let max = terms.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let sum: f64 = terms.iter().map(|t| (t - max).exp()).sum();
        max + sum.ln() - (self.centers.len() as f64).ln()
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn mixture_density() {
        let bias = AlignmentBias::new(vec![vec![0.0, 0.0], vec![1.0, 0.0]], 0.25).unwrap();
        // At the first centre: ½ (N(0) + N(d = 1)) with N(0) = 1/(2π·0.25).
        let n0 = 1.0 / (std::f64::consts::TAU * 0.25);
        let want = (0.5 * (n0 + n0 * (-0.5f64 / 0.25).exp())).ln();
        assert!((bias.log_density(&[0.0, 0.0]) - want).abs() < 1e-12);
        assert!(bias.log_density(&[5.0, 5.0]) < bias.log_density(&[0.5, 0.0]));
        assert_eq!(
            AlignmentBias::new(vec![], 1.0).unwrap().log_density(&[3.0]),
            0.0
        );
        assert!(AlignmentBias::new(vec![vec![0.0], vec![0.0, 1.0]], 1.0).is_err());
        assert!(AlignmentBias::new(vec![], 0.0).is_err());
    }
}
