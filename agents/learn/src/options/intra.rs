//! Intra-option value learning (Sutton, Precup & Singh 1998; the off-policy learning of seed
//! §2.1.3): after a primitive transition (s, a, r, s'), every option o that could have been
//! executing — s in its initiation set and its policy choosing a at s — has its value updated
//! as if it had been:
//!
//! Q(s, o) ← Q(s, o) + α_i [r + γ U(s', o) − Q(s, o)] φ_i(s),
//! U(s', o) = (1 − β_o(s')) Q(s', o) + β_o(s') max_{o'} Q(s', o'), and U = 0 at an episode end.

use crate::error::{LearnError, check_len};
use crate::qfunction::QFunction;

/// One intra-option update of `q`'s action `option`; returns δ. `phi_next = None` when s' ends
/// the episode; `terminates` is β_o(s') ∈ {0, 1}; `mask_next` restricts the max over s'.
///
/// # Errors
/// Mismatched lengths, an unknown action, or a non-finite reward.
#[allow(clippy::too_many_arguments)]
pub fn intra_option_update(
    q: &mut QFunction,
    steps: &[f64],
    phi: &[f64],
    phi_next: Option<&[f64]>,
    option: usize,
    reward: f64,
    gamma: f64,
    terminates: bool,
    mask_next: Option<&[bool]>,
) -> Result<f64, LearnError> {
    let f = q.features();
    check_len("step sizes", steps.len(), f)?;
    check_len("features", phi.len(), f)?;
    if option >= q.actions() {
        return Err(LearnError::ActionOutOfRange {
            action: option,
            actions: q.actions(),
        });
    }
    if !reward.is_finite() {
        return Err(LearnError::NonFinite { what: "reward" });
    }
    let u = match phi_next {
        None => 0.0,
        Some(pn) => {
            check_len("next features", pn.len(), f)?;
            if terminates {
                (0..q.actions())
                    .filter(|&b| mask_next.is_none_or(|m| m.get(b).copied().unwrap_or(false)))
                    .map(|b| q.value(b, pn))
                    .fold(f64::NEG_INFINITY, f64::max)
                    .max(f64::MIN)
            } else {
                q.value(option, pn)
            }
        }
    };
    let delta = reward + gamma * u - q.value(option, phi);
    for ((w, &s), &p) in q.weights_mut(option).iter_mut().zip(steps).zip(phi) {
        *w += delta * s * p;
    }
    Ok(delta)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn by_hand() {
        // One feature (φ = 1): Q(·, 0) = 3, Q(·, 1) = 1 (the option), α = 0.5, γ = 0.5.
        let mut q = QFunction::new(1, 2);
        q.weights_mut(0)[0] = 3.0;
        q.weights_mut(1)[0] = 1.0;
        // Continuing: U = Q(s', o) = 1; δ = 2 + 0.5·1 − 1 = 1.5; w = 1 + 0.75.
        let d = intra_option_update(
            &mut q,
            &[0.5],
            &[1.0],
            Some(&[1.0]),
            1,
            2.0,
            0.5,
            false,
            None,
        )
        .unwrap();
        assert_eq!((d, q.weights(1)[0]), (1.5, 1.75));
        // Terminating: U = max = 3; δ = 0 + 1.5 − 1.75 = −0.25.
        let d = intra_option_update(
            &mut q,
            &[0.5],
            &[1.0],
            Some(&[1.0]),
            1,
            0.0,
            0.5,
            true,
            None,
        )
        .unwrap();
        assert_eq!(d, -0.25);
        // Episode end: U = 0.
        let d = intra_option_update(&mut q, &[0.5], &[1.0], None, 1, 1.0, 0.5, true, None).unwrap();
        assert_eq!(d, 1.0 - 1.625);
        assert!(
            intra_option_update(&mut q, &[0.5], &[1.0], None, 2, 1.0, 0.5, true, None).is_err()
        );
    }
}
