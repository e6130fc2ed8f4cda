//! The segmenter's parameters (seed §5.2.1, §5.3): discount, expected segment length k, the
//! noise/weight prior, the particle filter's N and M, and the seed of its random draws.

use crate::error::CstError;
use crate::prior::NoisePrior;

/// Parameters of a [`crate::Segmenter`].
#[derive(Debug, Clone, PartialEq)]
pub struct SegmenterConfig {
    /// γ of the returns R_t; 0 makes the reward itself the regression target.
    pub gamma: f64,
    /// k, the expected segment length in steps (p = 1/k).
    pub expected_length: f64,
    /// The segment model's prior (σ_v², β_v, δ).
    pub prior: NoisePrior,
    /// N: resample when this many particles exist.
    pub max_particles: usize,
    /// M: how many particles resampling keeps.
    pub kept_particles: usize,
    /// Seed of the resampling draws (and of σ's random features).
    pub seed: u64,
}

impl SegmenterConfig {
    /// Regression data (γ = 0: each step's "reward" is its target y).
    pub fn regression(expected_length: f64, prior: NoisePrior) -> SegmenterConfig {
        SegmenterConfig {
            gamma: 0.0,
            expected_length,
            prior,
            max_particles: 100,
            kept_particles: 50,
            seed: 0,
        }
    }

    /// # Errors
    /// γ outside [0, 1], M = 0, or M ≥ N.
    pub fn validate(&self) -> Result<(), CstError> {
        if !(self.gamma.is_finite() && (0.0..=1.0).contains(&self.gamma)) {
            return Err(CstError::Parameter {
                name: "gamma",
                value: self.gamma,
                reason: "must be in [0, 1]",
            });
        }
        if self.kept_particles == 0 || self.kept_particles >= self.max_particles {
            return Err(CstError::Parameter {
                name: "kept_particles",
                value: self.kept_particles as f64,
                reason: "M must be at least 1 and below N (max_particles)",
            });
        }
        Ok(())
    }
}
