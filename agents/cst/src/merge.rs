//! The merge test of seed §5.2.2: whether two segments are better modelled as one skill
//! (eq. 5.3 over their summed statistics) or two (eq. 5.3 over the block-diagonal A of
//! eq. 5.6 and the stacked b of eq. 5.7), evaluated with the merge basis; and merging two
//! chains from their final segments back.

use nalgebra::{DMatrix, DVector};

use crate::error::CstError;
use crate::marginal::{Workspace, log_marginal_parts};
use crate::prior::NoisePrior;
use crate::segment::Segment;
use crate::stats::SegmentStats;

/// Parameters of merging (the seed uses a different noise prior than for segmentation, §5.4.1).
#[derive(Debug, Clone, PartialEq)]
pub struct MergeConfig {
    pub prior: NoisePrior,
    /// Require the segments' σ(x) boxes to intersect before testing (seed: "a fast test to
    /// ensure that the trajectory pairs actually overlap in state space").
    pub require_overlap: bool,
}

/// log P of the data of every segment in `groups`: the segments of one group share one weight
/// vector (their statistics summed), the groups have their own (A block-diagonal over groups,
/// b stacked), all share the noise variance — eq. 5.3 over the union of the data.
///
/// # Errors
/// An empty partition, or as [`log_marginal_parts`].
pub fn log_partition(
    groups: &[Vec<&SegmentStats>],
    prior: &NoisePrior,
    ws: &mut Workspace,
) -> Result<f64, CstError> {
    let dims: Vec<usize> = groups
        .iter()
        .map(|g| g.first().map_or(0, |s| s.features()))
        .collect();
    let total: usize = dims.iter().sum();
    if total == 0 {
        return Err(CstError::Incompatible {
            reason: "an empty partition",
        });
    }
    let mut a = DMatrix::zeros(total, total);
    let mut b = DVector::zeros(total);
    let (mut sum_r2, mut n) = (0.0, 0u64);
    let mut at = 0;
    for (group, &m) in groups.iter().zip(&dims) {
        for s in group {
            if s.features() != m {
                return Err(CstError::Incompatible {
                    reason: "segments of one group have different feature counts",
                });
            }
            let mut block = a.view_mut((at, at), (m, m));
            block += s.a_lower();
            let mut rows = b.rows_mut(at, m);
            rows += s.b();
            sum_r2 += s.sum_r2();
            n += s.points();
        }
        at += m;
    }
    log_marginal_parts(&a, &b, sum_r2, n, prior, ws)
}

/// log P(a, b | one skill) − log P(a, b | two skills): positive favours merging.
///
/// # Errors
/// Different feature counts, or as [`log_marginal_parts`].
pub fn merge_log_odds(
    a: &SegmentStats,
    b: &SegmentStats,
    prior: &NoisePrior,
    ws: &mut Workspace,
) -> Result<f64, CstError> {
    if a.features() != b.features() {
        return Err(CstError::Incompatible {
            reason: "feature counts differ",
        });
    }
    Ok(log_partition(&[vec![a, b]], prior, ws)? - log_partition(&[vec![a], vec![b]], prior, ws)?)
}

/// Whether two segments may be merged at all: same model and, if required, overlapping boxes.
pub fn mergeable(a: &Segment, b: &Segment, config: &MergeConfig) -> bool {
    a.model == b.model && (!config.require_overlap || a.region.overlaps(&b.region))
}

/// How two chains merge from their final segments back.
#[derive(Debug, Clone, PartialEq)]
pub struct ChainMerge {
    /// How many final segment pairs merged (the rest of each chain branches).
    pub merged: usize,
    /// The log odds of each pair tested, last pair first (the last entry is the one that
    /// failed, unless a chain ran out or the models or boxes differed).
    pub log_odds: Vec<f64>,
}

/// Merges chains `a` and `b` from their final segments back while the segments share a model,
/// overlap, and the single-skill likelihood beats the two-skill one.
///
/// # Errors
/// As [`merge_log_odds`].
pub fn merge_chains(
    a: &[Segment],
    b: &[Segment],
    config: &MergeConfig,
) -> Result<ChainMerge, CstError> {
    let mut ws = Workspace::new();
    let mut out = ChainMerge {
        merged: 0,
        log_odds: Vec::new(),
    };
    for (sa, sb) in a.iter().rev().zip(b.iter().rev()) {
        if !mergeable(sa, sb, config) {
            break;
        }
        let odds = merge_log_odds(
            sa.merge_or_segment_stats(),
            sb.merge_or_segment_stats(),
            &config.prior,
            &mut ws,
        )?;
        out.log_odds.push(odds);
        if odds <= 0.0 {
            break;
        }
        out.merged += 1;
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use crate::marginal::log_marginal;
    use rand::{Rng, SeedableRng};

    fn line(rng: &mut impl Rng, w: [f64; 2], n: usize) -> SegmentStats {
        let mut s = SegmentStats::new(2, 0.0);
        for _ in 0..n {
            let x: f64 = rng.random();
            s.push(
                &[1.0, x],
                w[0] + w[1] * x + 0.1 * crate::synthetic::normal(rng),
            );
        }
        s
    }

    #[test]
    fn one_group_is_the_summed_statistics_and_blocks_factor() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        let (a, b) = (
            line(&mut rng, [1.0, 2.0], 30),
            line(&mut rng, [0.0, -1.0], 20),
        );
        let prior = NoisePrior::new(0.5, 2.0, 10.0).unwrap();
        let mut ws = Workspace::new();
        let one = log_partition(&[vec![&a, &b]], &prior, &mut ws).unwrap();
        let want = log_marginal(&a.combined(&b).unwrap(), &prior, &mut ws).unwrap();
        assert!((one - want).abs() < 1e-10);
        // A single block is eq. 5.3 of that segment alone.
        let single = log_partition(&[vec![&a]], &prior, &mut ws).unwrap();
        assert!((single - log_marginal(&a, &prior, &mut ws).unwrap()).abs() < 1e-10);
    }

    #[test]
    fn same_line_merges_different_lines_do_not() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2);
        let prior = NoisePrior::from_variance(0.01, 0.001, 100.0).unwrap();
        let mut ws = Workspace::new();
        let a = line(&mut rng, [1.0, 2.0], 60);
        let same = line(&mut rng, [1.0, 2.0], 60);
        let other = line(&mut rng, [1.5, 1.0], 60);
        assert!(merge_log_odds(&a, &same, &prior, &mut ws).unwrap() > 0.0);
        assert!(merge_log_odds(&a, &other, &prior, &mut ws).unwrap() < 0.0);
        assert!(merge_log_odds(&a, &SegmentStats::new(3, 0.0), &prior, &mut ws).is_err());
    }
}
