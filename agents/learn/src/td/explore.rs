//! Action selection: greedy with seeded uniform tie-breaking, and ε-greedy, both over an
//! optional mask of available actions.

use rand::Rng;

/// An action chosen from Q(s, ·).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Choice {
    pub action: usize,
    /// max over the available actions of Q(s, ·).
    pub max: f64,
    /// Q(s, action) equals that maximum (false for a non-greedy exploratory choice).
    pub greedy: bool,
}

#[inline]
fn allowed(mask: Option<&[bool]>, a: usize) -> bool {
    mask.is_none_or(|m| m.get(a).copied().unwrap_or(false))
}

/// The maximum over the available actions and how many attain it; `None` if none is available.
#[inline]
fn max_and_ties(q: &[f64], mask: Option<&[bool]>) -> Option<(f64, usize, usize)> {
    let mut best: Option<(f64, usize, usize)> = None; // (max, first argmax, ties)
    for (a, &v) in q.iter().enumerate() {
        if !allowed(mask, a) {
            continue;
        }
        best = match best {
            None => Some((v, a, 1)),
            Some((m, _, _)) if v > m => Some((v, a, 1)),
            Some((m, first, n)) if v == m => Some((m, first, n + 1)),
            keep => keep,
        };
    }
    best
}

/// The `k`-th action (from 0) among those available with value `target` (or all available if
/// `target` is `None`).
#[inline]
fn nth(q: &[f64], mask: Option<&[bool]>, target: Option<f64>, k: usize) -> usize {
    let mut seen = 0;
    for (a, &v) in q.iter().enumerate() {
        if allowed(mask, a) && target.is_none_or(|t| v == t) {
            if seen == k {
                return a;
            }
            seen += 1;
        }
    }
    0
}

/// A greedy action, ties broken uniformly at random (the RNG is used only when there is a tie).
pub fn greedy<R: Rng + ?Sized>(q: &[f64], mask: Option<&[bool]>, rng: &mut R) -> Option<Choice> {
    let (max, first, ties) = max_and_ties(q, mask)?;
    let action = if ties > 1 {
        nth(q, mask, Some(max), rng.random_range(0..ties))
    } else {
        first
    };
    Some(Choice {
        action,
        max,
        greedy: true,
    })
}

/// With probability ε a uniformly random available action, otherwise [`greedy`]. Draws one
/// uniform number per call when ε > 0 (and one more to pick the random or tied action).
pub fn epsilon_greedy<R: Rng + ?Sized>(
    q: &[f64],
    mask: Option<&[bool]>,
    epsilon: f64,
    rng: &mut R,
) -> Option<Choice> {
    if epsilon > 0.0 && rng.random::<f64>() < epsilon {
        let (max, _, _) = max_and_ties(q, mask)?;
        let n = q
            .iter()
            .enumerate()
            .filter(|&(a, _)| allowed(mask, a))
            .count();
        let action = nth(q, mask, None, rng.random_range(0..n));
        Some(Choice {
            action,
            max,
            greedy: q[action] == max,
        })
    } else {
        greedy(q, mask, rng)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn greedy_breaks_ties_uniformly_and_reproducibly() {
        let q = [1.0, 3.0, 3.0, 0.0, 3.0];
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let mut counts = [0usize; 5];
        for _ in 0..3000 {
            counts[greedy(&q, None, &mut rng).unwrap().action] += 1;
        }
        assert_eq!(counts[0] + counts[3], 0);
        for &c in &[counts[1], counts[2], counts[4]] {
            assert!((800..1200).contains(&c), "{counts:?}");
        }
        let mut a = ChaCha8Rng::seed_from_u64(9);
        let mut b = ChaCha8Rng::seed_from_u64(9);
        for _ in 0..100 {
            assert_eq!(greedy(&q, None, &mut a), greedy(&q, None, &mut b));
        }
    }

    #[test]
    fn masks_restrict_and_epsilon_explores() {
        let q = [5.0, 1.0, 2.0];
        let mask = [false, true, true];
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let c = greedy(&q, Some(&mask), &mut rng).unwrap();
        assert_eq!((c.action, c.max), (2, 2.0));
        assert!(greedy(&q, Some(&[false; 3]), &mut rng).is_none());
        let mut explored = 0;
        for _ in 0..10_000 {
            let c = epsilon_greedy(&q, Some(&mask), 0.2, &mut rng).unwrap();
            assert!(c.action != 0);
            assert_eq!(c.greedy, c.action == 2);
            explored += usize::from(c.action == 1);
        }
        // P(action 1) = ε/2 = 0.1.
        assert!((800..1200).contains(&explored), "{explored}");
    }
}
