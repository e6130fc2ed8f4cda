//! The option reward of seed eq. 3.2: R_o(s) = R(s) + c·T(s), the task reward plus a
//! completion reward c when the option's target event T is triggered.

/// R + c·T for a step with task reward `reward` that did (`triggered`) or did not reach the
/// target.
#[inline]
pub fn option_reward(reward: f64, completion: f64, triggered: bool) -> f64 {
    if triggered {
        reward + completion
    } else {
        reward
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn by_hand() {
        assert_eq!(option_reward(-5.0, 100.0, false), -5.0);
        assert_eq!(option_reward(-5.0, 100.0, true), 95.0);
        assert_eq!(option_reward(10_000.0, 0.0, true), 10_000.0);
    }
}
