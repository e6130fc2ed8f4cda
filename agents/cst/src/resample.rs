//! Stratified Optimal Resampling (Fearnhead & Liu 2007; DESIGN §5): down to exactly M
//! particles, keeping the heaviest with certainty and the rest by one stratified draw, so that
//! every particle's expected resampled weight equals its normalised weight.
//!
//! With normalised weights w_i: find c with Σ min(1, c w_i) = M (sort descending; k = 0;
//! repeat c = (M − k)/Σ_{i≥k} w_(i), k = #{c w_i > 1} until k stops changing); keep every
//! particle with c w_i > 1 at its weight; walk the others in order with u ~ U(0, 1/c]:
//! u −= w_i, and when u ≤ 0 keep the particle at weight 1/c and add 1/c to u. A particle with
//! c w_i ≤ 1 covers at most one of the M − k stratified points u, u + 1/c, …, so it is kept
//! with probability c w_i: E[weight] = w_i.
//!
//! [`select`] walks the uncertain particles in the order of a caller's key, so the result does
//! not depend on the order the particles are stored in.

use rand::Rng;

/// A kept particle: its index in the input and its resampled (normalised) weight.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Kept {
    pub index: usize,
    pub weight: f64,
}

/// Normalised weights from log weights (−∞ allowed; all −∞ gives all zero).
pub fn normalise(log_weights: &[f64]) -> Vec<f64> {
    let max = log_weights
        .iter()
        .copied()
        .fold(f64::NEG_INFINITY, f64::max);
    if max == f64::NEG_INFINITY || max.is_nan() {
        return vec![0.0; log_weights.len()];
    }
    let w: Vec<f64> = log_weights.iter().map(|&l| (l - max).exp()).collect();
    let total: f64 = w.iter().sum();
    w.into_iter().map(|x| x / total).collect()
}

/// SOR of particles with `log_weights`, walked in input order, down to `m` particles (all of
/// them if there are no more than `m`). `rng` draws the stratified offset.
pub fn stratified_optimal<R: Rng + ?Sized>(
    log_weights: &[f64],
    m: usize,
    rng: &mut R,
) -> Vec<Kept> {
    // U(0, 1]: 1 − U[0, 1).
    let offset = 1.0 - rng.random::<f64>();
    stratified_optimal_at(log_weights, m, offset)
}

/// [`stratified_optimal`] with the offset given: the first stratified point is `offset / c`,
/// `offset ∈ (0, 1]`. Exactly `min(m, len)` particles are kept, in input order.
pub fn stratified_optimal_at(log_weights: &[f64], m: usize, offset: f64) -> Vec<Kept> {
    let n = log_weights.len();
    let w = normalise(log_weights);
    if n <= m {
        return (0..n)
            .map(|index| Kept {
                index,
                weight: w[index],
            })
            .collect();
    }
    if m == 0 {
        return Vec::new();
    }
    // Heaviest first; ties (and weights that underflowed to 0) by log weight, then index.
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&i, &j| {
        w[j].total_cmp(&w[i])
            .then(log_weights[j].total_cmp(&log_weights[i]))
            .then(i.cmp(&j))
    });
    let positive = w.iter().filter(|&&x| x > 0.0).count();
    if positive <= m {
        // Every particle with weight is kept; the rest of the M are the most probable of the
        // weightless ones (weight 0: they carry no mass either way).
        let mut keep: Vec<usize> = order[..m].to_vec();
        keep.sort_unstable();
        return keep
            .into_iter()
            .map(|index| Kept {
                index,
                weight: w[index],
            })
            .collect();
    }
    // suffix[k] = Σ_{i≥k} w_(i), summed from the smallest up.
    let mut suffix = vec![0.0; n + 1];
    for k in (0..n).rev() {
        suffix[k] = suffix[k + 1] + w[order[k]];
    }
    let mut k = 0usize;
    for _ in 0..=n {
        let c = (m - k) as f64 / suffix[k];
        let next = order.partition_point(|&i| c * w[i] > 1.0).min(m - 1);
        if next == k {
            break;
        }
        k = next;
    }
    let c = (m - k) as f64 / suffix[k];
    let mut certain = vec![false; n];
    for &i in &order[..k] {
        certain[i] = true;
    }
    let step = 1.0 / c;
    let need = m - k;
    let mut u = offset.clamp(f64::MIN_POSITIVE, 1.0) * step;
    let mut chosen = vec![false; n];
    let mut taken = 0usize;
    let rest: Vec<usize> = (0..n).filter(|&i| !certain[i]).collect();
    for (pos, &i) in rest.iter().enumerate() {
        if taken == need {
            break;
        }
        u -= w[i];
        // The second condition only acts when rounding left the walk short of its last
        // stratum: the remaining particles are then all needed.
        if u <= 0.0 || rest.len() - pos == need - taken {
            chosen[i] = true;
            taken += 1;
            u += step;
        }
    }
    (0..n)
        .filter_map(|i| {
            if certain[i] {
                Some(Kept {
                    index: i,
                    weight: w[i],
                })
            } else if chosen[i] {
                Some(Kept {
                    index: i,
                    weight: step,
                })
            } else {
                None
            }
        })
        .collect()
}

/// SOR walking the particles in ascending `keys` order (any total order the caller fixes,
/// e.g. changepoint time then model): the kept set is the same however the particles are
/// stored. Returns the kept input indices, in input order.
pub fn select<K: Ord, R: Rng + ?Sized>(
    log_weights: &[f64],
    keys: &[K],
    m: usize,
    rng: &mut R,
) -> Vec<usize> {
    debug_assert_eq!(log_weights.len(), keys.len());
    let mut order: Vec<usize> = (0..keys.len()).collect();
    order.sort_by(|&i, &j| keys[i].cmp(&keys[j]));
    let sorted: Vec<f64> = order.iter().map(|&i| log_weights[i]).collect();
    let mut kept: Vec<usize> = stratified_optimal(&sorted, m, rng)
        .into_iter()
        .map(|k| order[k.index])
        .collect();
    kept.sort_unstable();
    kept
}

#[cfg(test)]
mod tests;
