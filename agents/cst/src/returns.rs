//! Returns to the end of a whole trajectory, R_t = Σ_{k≥t} γ^{k−t} r_k (seed eq. 5.5), by one
//! backward pass: for a complete trajectory the regression targets of §5.2.1 are known
//! exactly, and segmenting (x_t, R_t) with γ = 0 is plain changepoint regression.

/// R_t for every step of `rewards`.
pub fn returns(rewards: &[f64], gamma: f64) -> Vec<f64> {
    let mut out = vec![0.0; rewards.len()];
    let mut acc = 0.0;
    for (o, &r) in out.iter_mut().zip(rewards).rev() {
        acc = r + gamma * acc;
        *o = acc;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn discounted_sums_to_the_end() {
        let r = returns(&[1.0, 0.0, 2.0], 0.5);
        assert_eq!(r, vec![1.0 + 0.5 * 0.5 * 2.0, 0.5 * 2.0, 2.0]);
        assert!(returns(&[], 0.9).is_empty());
    }
}
