//! SMDP quantities for temporally extended actions (seed §2.1.3, eq. 2.14): the discounted
//! reward accumulated while an option runs, its duration τ, and the discount γ^τ.

/// Accumulates r = Σ_{k<τ} γ^k r_{t+k+1} over an option's execution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SmdpReturn {
    gamma: f64,
    reward: f64,
    discount: f64,
    steps: u32,
}

impl SmdpReturn {
    pub fn new(gamma: f64) -> SmdpReturn {
        SmdpReturn {
            gamma,
            reward: 0.0,
            discount: 1.0,
            steps: 0,
        }
    }

    /// Adds the reward of the next primitive step.
    pub fn add(&mut self, r: f64) {
        self.reward += self.discount * r;
        self.discount *= self.gamma;
        self.steps += 1;
    }

    /// The accumulated discounted reward.
    pub fn reward(&self) -> f64 {
        self.reward
    }

    /// τ, the number of primitive steps so far.
    pub fn duration(&self) -> u32 {
        self.steps
    }

    /// γ^τ.
    pub fn discount(&self) -> f64 {
        self.discount
    }
}

/// The SMDP TD target of eq. 2.14, r + γ^τ V(s'): `next_value = None` for a terminal s'.
pub fn smdp_target(reward: f64, gamma: f64, duration: u32, next_value: Option<f64>) -> f64 {
    reward + next_value.map_or(0.0, |v| discount(gamma, duration) * v)
}

/// γ^τ.
#[inline]
pub fn discount(gamma: f64, duration: u32) -> f64 {
    match duration {
        1 => gamma,
        d => gamma.powi(i32::try_from(d).unwrap_or(i32::MAX)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn discounting_by_hand() {
        let mut r = SmdpReturn::new(0.5);
        for x in [4.0, 8.0, 16.0] {
            r.add(x);
        }
        // 4 + 0.5·8 + 0.25·16 = 12, γ^3 = 0.125
        assert_eq!(r.reward(), 12.0);
        assert_eq!(r.duration(), 3);
        assert_eq!(r.discount(), 0.125);
        assert_eq!(smdp_target(12.0, 0.5, 3, Some(8.0)), 13.0);
        assert_eq!(smdp_target(12.0, 0.5, 3, None), 12.0);
        assert_eq!(discount(0.9, 2), 0.81);
        assert_eq!(discount(1.0, 1000), 1.0);
    }
}
