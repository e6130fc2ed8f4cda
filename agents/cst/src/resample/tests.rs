//! Tests of Stratified Optimal Resampling: exact count, unbiasedness (by enumerating the
//! stratified offset, and by random draws), and independence from the storage order.
#![allow(clippy::unwrap_used)]

use super::*;
use proptest::prelude::*;
use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;

/// Log weights: a spread of magnitudes, some −∞ (underflowed particles).
fn log_weights() -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec(
        prop_oneof![
            8 => -30.0f64..0.0,
            1 => -2000.0f64..-800.0,
            1 => Just(f64::NEG_INFINITY),
        ],
        1..60,
    )
}

/// Mean resampled weight of every particle over `k` offsets on a midpoint grid of (0, 1].
fn mean_over_offsets(lw: &[f64], m: usize, k: usize) -> Vec<f64> {
    let mut mean = vec![0.0; lw.len()];
    for i in 0..k {
        for kept in stratified_optimal_at(lw, m, (i as f64 + 0.5) / k as f64) {
            mean[kept.index] += kept.weight / k as f64;
        }
    }
    mean
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn keeps_exactly_m_distinct_particles(lw in log_weights(), m in 1usize..40, offset in 0.0f64..=1.0) {
        let kept = stratified_optimal_at(&lw, m, offset);
        prop_assert_eq!(kept.len(), m.min(lw.len()));
        for pair in kept.windows(2) {
            prop_assert!(pair[0].index < pair[1].index);
        }
        let total: f64 = kept.iter().map(|k| k.weight).sum();
        if lw.iter().any(|l| l.is_finite()) {
            prop_assert!((total - 1.0).abs() < 1e-9, "total weight {}", total);
        }
    }

    #[test]
    fn unbiased_over_the_stratified_offset(lw in log_weights(), m in 1usize..30) {
        let w = normalise(&lw);
        let k = 2000;
        let mean = mean_over_offsets(&lw, m, k);
        for (i, (&got, &want)) in mean.iter().zip(&w).enumerate() {
            // A particle is kept on at most two offset intervals of total length c·w_i, each
            // misjudged by the midpoint grid by at most one cell: 2/k of 1/c ≤ 2/k.
            prop_assert!((got - want).abs() <= 2.0 / k as f64 + 1e-9,
                "particle {}: mean weight {} vs {}", i, got, want);
        }
    }

    #[test]
    fn the_kept_set_does_not_depend_on_storage_order(lw in log_weights(), m in 1usize..40, seed in any::<u64>()) {
        let keys: Vec<(usize, usize)> = (0..lw.len()).map(|i| (i / 3, i % 3)).collect();
        let kept = select(&lw, &keys, m, &mut ChaCha8Rng::seed_from_u64(seed));
        let mut kept_keys: Vec<_> = kept.iter().map(|&i| keys[i]).collect();
        kept_keys.sort_unstable();
        let mut perm: Vec<usize> = (0..lw.len()).collect();
        perm.shuffle(&mut ChaCha8Rng::seed_from_u64(seed ^ 0x5555));
        let lw2: Vec<f64> = perm.iter().map(|&i| lw[i]).collect();
        let keys2: Vec<(usize, usize)> = perm.iter().map(|&i| keys[i]).collect();
        let kept2 = select(&lw2, &keys2, m, &mut ChaCha8Rng::seed_from_u64(seed));
        let mut kept_keys2: Vec<_> = kept2.iter().map(|&i| keys2[i]).collect();
        kept_keys2.sort_unstable();
        prop_assert_eq!(kept_keys, kept_keys2);
    }
}

#[test]
fn unbiased_over_random_draws() {
    let lw: Vec<f64> = [0.5, 0.2, 0.1, 0.08, 0.05, 0.03, 0.02, 0.01, 0.005, 0.005]
        .iter()
        .map(|w: &f64| w.ln())
        .collect();
    let w = normalise(&lw);
    let m = 4;
    let draws = 200_000;
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let mut sum = vec![0.0; lw.len()];
    let mut sum2 = vec![0.0; lw.len()];
    for _ in 0..draws {
        let mut this = vec![0.0; lw.len()];
        for k in stratified_optimal(&lw, m, &mut rng) {
            this[k.index] = k.weight;
        }
        for i in 0..lw.len() {
            sum[i] += this[i];
            sum2[i] += this[i] * this[i];
        }
    }
    for i in 0..lw.len() {
        let mean = sum[i] / f64::from(draws);
        let var = sum2[i] / f64::from(draws) - mean * mean;
        let se = (var / f64::from(draws)).sqrt();
        assert!(
            (mean - w[i]).abs() <= 5.0 * se + 1e-12,
            "particle {i}: {mean} vs {} (se {se})",
            w[i]
        );
    }
}

#[test]
fn heavy_particles_are_kept_with_certainty() {
    // c solves Σ min(1, c w) = 3: the 0.6 particle is certain, the rest share two strata.
    let lw: Vec<f64> = [0.6, 0.1, 0.1, 0.1, 0.1]
        .iter()
        .map(|w: &f64| w.ln())
        .collect();
    for i in 0..100 {
        let kept = stratified_optimal_at(&lw, 3, (f64::from(i) + 0.5) / 100.0);
        assert_eq!(kept.len(), 3);
        assert_eq!(kept[0].index, 0);
        assert!((kept[0].weight - 0.6).abs() < 1e-12);
        // c = 2 / 0.4 = 5: the others carry 1/c = 0.2.
        assert!(kept[1..].iter().all(|k| (k.weight - 0.2).abs() < 1e-12));
    }
    // Fewer particles than M: all kept at their weights.
    let kept = stratified_optimal_at(&lw, 9, 0.5);
    assert_eq!(kept.len(), 5);
}
