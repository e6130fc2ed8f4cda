//! Sample trajectories of one Playroom option target (seed §4.3), as `skillbus abstraction
//! sample` writes them to try abstraction selection with.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use skillbus_sim::playroom::{OptionTarget, SamplePolicy, option_trajectory};
use skillbus_wire::msg::Trajectory;

use crate::ExperimentError;

/// Which samples to draw.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlayroomSamples {
    pub target: OptionTarget,
    pub policy: SamplePolicy,
    pub count: usize,
    /// Step cap of each trajectory (the random policy's are cut there).
    pub max_steps: usize,
    pub seed: u64,
}

/// The option target named `name` (`EFFECTOR-OBJECT`, e.g. `hand-ball`).
///
/// # Errors
/// No target has that name (the message lists them).
pub fn target_named(name: &str) -> Result<OptionTarget, ExperimentError> {
    OptionTarget::all()
        .into_iter()
        .find(|t| t.name() == name)
        .ok_or_else(|| {
            let names: Vec<String> = OptionTarget::all().iter().map(OptionTarget::name).collect();
            ExperimentError::Invalid(format!(
                "unknown target {name}; one of {}",
                names.join(", ")
            ))
        })
}

impl PlayroomSamples {
    /// The trajectories, `TARGET-POLICY-i`, a function of the seed.
    pub fn trajectories(&self) -> Vec<Trajectory> {
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        (0..self.count)
            .map(|i| {
                let mut t = option_trajectory(&mut rng, self.target, self.policy, self.max_steps);
                t.id = format!("{}-{}-{i}", self.target.name(), self.policy.name());
                t
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn samples_are_named_and_reproducible() {
        let s = PlayroomSamples {
            target: target_named("hand-ball").unwrap(),
            policy: SamplePolicy::Optimal,
            count: 2,
            max_steps: 100,
            seed: 3,
        };
        let a = s.trajectories();
        assert_eq!(a.len(), 2);
        assert_eq!(a[1].id, "hand-ball-optimal-1");
        assert_eq!(a, s.trajectories());
        let e = target_named("hand-moon").unwrap_err().to_string();
        assert!(e.contains("unknown target hand-moon; one of ") && e.contains("hand-ball"));
    }
}
