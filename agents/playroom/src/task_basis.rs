//! The task level's features over the raw Playroom state (seed §4.2.2: "for each of the four
//! settings of the lights and music … a set of 30 variables", 10th-order independent Fourier
//! basis, 1320 functions per action), in one of two readings of the inactive settings:
//!
//! * [`TaskFeatures::Gated`] — the library's null abstraction: an inactive setting's 30
//!   variables take the constant [`GATED_OFF`], where every Fourier term is cos 0 = 1. Those
//!   330 features are then all at their largest, so every TD update moves the weights of the
//!   three inactive settings by α_i δ e_i (a spike at Δ = −1 and a shift of roughly −0.5 α δ per
//!   variable elsewhere): learning in the setting the agent is in (mostly lights off, music
//!   off) drags the values of the other settings, where the reward is.
//! * [`TaskFeatures::Blocks`] — an inactive setting's 330 features are 0: each setting has
//!   its own weights, untouched while the agent is elsewhere, and the per-variable constant
//!   terms (c = 0) of the active block are its bias. This is the linear reading of "a set of 30
//!   variables for each setting" (a product of a one-hot setting indicator and the 30-variable
//!   basis). The default: the seed is silent, and with `Gated` even agents given optimal
//!   options stopped finishing episodes after the first (issue 6, helper playopt's notes).

use skillbus_learn::{Basis, FourierBasis};
use skillbus_sim::playroom::STATE_DIM;
use skillbus_sim::playroom::features::{
    DIFF_BOUNDS, DIFFERENCES, GATED_OFF, TASK_FEATURES, TASK_FOURIER, differences, setting,
};
use skillbus_wire::msg::StateFeature;

use crate::error::PlayroomError;

/// How the task level encodes the settings that are not active.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TaskFeatures {
    /// The library's null abstraction (inactive settings at the constant −1).
    Gated,
    /// Inactive settings' features are zero (the default).
    #[default]
    Blocks,
}

/// φ of the task level: 4 settings × the 10th-order independent basis over 30 differences.
#[derive(Debug, Clone)]
pub struct TaskBasis {
    kind: TaskFeatures,
    /// Per difference, the (effector, object) state indices it subtracts.
    pairs: Vec<(usize, usize)>,
    /// Over 30 differences ([`TaskFeatures::Blocks`]) or 120 gated ones ([`TaskFeatures::Gated`]).
    inner: FourierBasis,
}

impl TaskBasis {
    /// # Errors
    /// The basis cannot be built (it always can for the Playroom's constants).
    pub fn new(kind: TaskFeatures) -> Result<TaskBasis, PlayroomError> {
        let pairs = differences()
            .iter()
            .filter_map(|f| match f {
                StateFeature::Diff(a, b) => Some((*a as usize, *b as usize)),
                _ => None,
            })
            .collect::<Vec<_>>();
        if pairs.len() != DIFFERENCES {
            return Err(PlayroomError::NotPlayroom(format!(
                "{} difference features, expected {DIFFERENCES}",
                pairs.len()
            )));
        }
        let inputs = match kind {
            TaskFeatures::Gated => TASK_FEATURES,
            TaskFeatures::Blocks => DIFFERENCES,
        };
        let inner = FourierBasis::new(TASK_FOURIER, vec![DIFF_BOUNDS; inputs])?;
        Ok(TaskBasis { kind, pairs, inner })
    }

    pub fn kind(&self) -> TaskFeatures {
        self.kind
    }

    /// Functions per setting block (the whole basis when gated).
    fn block(&self) -> usize {
        self.inner.len()
    }
}

impl Basis for TaskBasis {
    fn inputs(&self) -> usize {
        STATE_DIM
    }

    fn len(&self) -> usize {
        match self.kind {
            TaskFeatures::Gated => self.inner.len(),
            TaskFeatures::Blocks => 4 * self.inner.len(),
        }
    }

    fn eval_into(&self, x: &[f64], out: &mut [f64], scratch: &mut Vec<f64>) {
        // Flags other than 0/1 never occur in the Playroom; treat them as the off setting.
        let k = setting(x).unwrap_or(0);
        let mut diffs = [0.0; DIFFERENCES];
        for (d, &(a, b)) in diffs.iter_mut().zip(&self.pairs) {
            *d = x[a] - x[b];
        }
        match self.kind {
            TaskFeatures::Gated => {
                let mut gated = [GATED_OFF; TASK_FEATURES];
                gated[DIFFERENCES * k..DIFFERENCES * (k + 1)].copy_from_slice(&diffs);
                self.inner.eval_into(&gated, out, scratch);
            }
            TaskFeatures::Blocks => {
                let n = self.block();
                out.fill(0.0);
                self.inner
                    .eval_into(&diffs, &mut out[n * k..n * (k + 1)], scratch);
            }
        }
    }

    fn step_scale(&self, i: usize) -> f64 {
        self.inner.step_scale(i % self.block())
    }

    fn max_abs_feature(&self) -> f64 {
        self.inner.max_abs_feature()
    }

    fn constant_weights(&self, value: f64) -> Option<Vec<f64>> {
        match self.kind {
            TaskFeatures::Gated => self.inner.constant_weights(value),
            TaskFeatures::Blocks => {
                // One block is live at a time: its constant weights in every block.
                let w = self.inner.constant_weights(value)?;
                Some(w.iter().cycle().take(4 * w.len()).copied().collect())
            }
        }
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use skillbus_learn::AbstractionMap;
    use skillbus_sim::playroom::NUM_ACTIONS;
    use skillbus_sim::playroom::features::null_abstraction;

    fn state(light: f64, music: f64) -> Vec<f64> {
        let mut s: Vec<f64> = (0..STATE_DIM).map(|i| 0.03 + 0.047 * i as f64).collect();
        s[16] = light;
        s[17] = music;
        s
    }

    #[test]
    fn gated_equals_the_library_null_abstraction() {
        let b = TaskBasis::new(TaskFeatures::Gated).unwrap();
        let map = AbstractionMap::new(&null_abstraction(), STATE_DIM, NUM_ACTIONS).unwrap();
        let reference = map.basis().unwrap();
        let mut rng = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(1);
        for (l, m) in [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0)] {
            let s = state(l, m);
            let mut out = vec![0.0; b.len()];
            b.eval_into(&s, &mut out, &mut Vec::new());
            let x = map.map(&s, &mut rng).unwrap();
            let expected = reference.eval(&x);
            assert_eq!(out.len(), 1320);
            for (a, e) in out.iter().zip(&expected) {
                assert!((a - e).abs() < 1e-12);
            }
            assert!((0..1320).all(|i| b.step_scale(i) == reference.step_scale(i)));
        }
    }

    #[test]
    fn blocks_are_zero_outside_the_active_setting() {
        let b = TaskBasis::new(TaskFeatures::Blocks).unwrap();
        assert_eq!(b.len(), 1320);
        for (k, (l, m)) in [(0.0, 0.0), (0.0, 1.0), (1.0, 0.0), (1.0, 1.0)]
            .into_iter()
            .enumerate()
        {
            let mut out = vec![9.0; b.len()];
            b.eval_into(&state(l, m), &mut out, &mut Vec::new());
            for (i, v) in out.iter().enumerate() {
                if i / 330 == k {
                    assert!(v.abs() <= 1.0 + 1e-9);
                } else {
                    assert_eq!(*v, 0.0, "feature {i} in setting {k}");
                }
            }
            // The per-variable constant terms of the live block are 1.
            assert_eq!(out[330 * k], 1.0);
            // A constant value is w·φ = value in every setting.
            let w = b.constant_weights(-3.5).unwrap();
            let v: f64 = w.iter().zip(&out).map(|(a, b)| a * b).sum();
            assert!((v + 3.5).abs() < 1e-9);
        }
        assert_eq!(b.step_scale(0), b.step_scale(330));
    }

    /// The interference the gated encoding has and the blocks do not: TD updates made while the
    /// lights and music are off change the values of the light-and-music-on setting.
    #[test]
    fn learning_in_one_setting_leaves_the_others_alone_only_with_blocks() {
        use skillbus_learn::{Agent, TdConfig};
        let moved = |kind| {
            let basis = TaskBasis::new(kind).unwrap();
            let mut agent = Agent::new(
                basis,
                NUM_ACTIONS,
                TdConfig::sarsa(0.00005, 1.0, 0.9, 0.0),
                3,
            )
            .unwrap();
            let on = state(1.0, 1.0);
            let before = agent.values(&on).unwrap();
            let mut s = state(0.0, 0.0);
            agent.begin(&s).unwrap();
            for i in 0..50 {
                s[0] = 0.1 + 0.01 * f64::from(i);
                agent.step(-1.0, &s, false).unwrap();
            }
            let after = agent.values(&on).unwrap();
            before
                .iter()
                .zip(&after)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max)
        };
        assert_eq!(moved(TaskFeatures::Blocks), 0.0);
        assert!(
            moved(TaskFeatures::Gated) > 0.1,
            "{}",
            moved(TaskFeatures::Gated)
        );
    }
}
