//! Parameters of abstraction selection, with the seed's §4.2.2–4.3 values as defaults.

use crate::error::SelectError;
pub use skillbus_wire::msg::SampleCount;

/// Default regularisation η (seed §4.2.2: "η = 0.0001").
pub const DEFAULT_ETA: f64 = 1e-4;
/// Default constant ρ (seed §4.3: "we use ρ = 0.95 for the remainder of our experiments").
pub const DEFAULT_RHO: f64 = 0.95;
/// Default discount γ (seed §4.2.2: every Playroom learner uses γ = 1).
pub const DEFAULT_GAMMA: f64 = 1.0;

/// How samples are weighted and fitted.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SelectorConfig {
    /// Discount of the Monte Carlo returns R_k = Σ_{j≥k} γ^{j−k} r_j, in `[0, 1]`.
    pub gamma: f64,
    /// ρ used for a sample that does not carry its own (Fig. 4.2, line 7), in `(0, 1]`.
    pub rho: f64,
    /// Ridge regularisation η of w = (A + ηI)⁻¹ b (eq. 4.7), finite and `>= 0`.
    pub eta: f64,
    /// Fit every abstraction with a Fourier basis of this order (keeping its kind) instead of
    /// the order it declares. Seed §4.1.2/§4.3: select with a low order (2nd) and learn with
    /// the declared one; see [`crate::InitialValue::upgrade`] to carry the weights over.
    pub selection_order: Option<u32>,
    /// Seed of the per-abstraction generators that draw `StateFeature::Random` values.
    pub seed: u64,
    /// The sample size n of the likelihood and of the BIC penalty (m, or an effective size
    /// of the ρ̄ weights); see [`SampleCount`] and [`crate::fit`]. Default: Kish's effective
    /// size (the seed's literal m lets the null abstraction win on random-policy trajectories).
    pub sample_count: SampleCount,
}

impl Default for SelectorConfig {
    fn default() -> Self {
        SelectorConfig {
            gamma: DEFAULT_GAMMA,
            rho: DEFAULT_RHO,
            eta: DEFAULT_ETA,
            selection_order: None,
            seed: 0,
            sample_count: SampleCount::default(),
        }
    }
}

impl SelectorConfig {
    /// Checks every parameter's range.
    ///
    /// # Errors
    /// [`SelectError::Parameter`] naming the first parameter out of range.
    pub fn validate(&self) -> Result<(), SelectError> {
        check_gamma(self.gamma)?;
        check_rho("rho", self.rho)?;
        check_eta(self.eta)
    }
}

fn parameter(name: &'static str, value: f64, reason: &'static str) -> SelectError {
    SelectError::Parameter {
        name,
        value,
        reason,
    }
}

pub(crate) fn check_gamma(gamma: f64) -> Result<(), SelectError> {
    if gamma.is_finite() && (0.0..=1.0).contains(&gamma) {
        Ok(())
    } else {
        Err(parameter("gamma", gamma, "must be in [0, 1]"))
    }
}

/// ρ must lie in `(0, 1]`: the seed allows 0 ≤ ρ ≤ 1 (§4.1.1), but ρ = 0 erases the whole
/// trajectory so far and makes ln ρ̄ of eq. 4.5 undefined.
pub(crate) fn check_rho(name: &'static str, rho: f64) -> Result<(), SelectError> {
    if rho.is_finite() && rho > 0.0 && rho <= 1.0 {
        Ok(())
    } else {
        Err(parameter(name, rho, "must be in (0, 1]"))
    }
}

pub(crate) fn check_eta(eta: f64) -> Result<(), SelectError> {
    if eta.is_finite() && eta >= 0.0 {
        Ok(())
    } else {
        Err(parameter("eta", eta, "must be finite and >= 0"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_the_seeds_and_ranges_are_checked() {
        let c = SelectorConfig::default();
        assert_eq!((c.gamma, c.rho, c.eta), (1.0, 0.95, 1e-4));
        assert_eq!(c.sample_count, SampleCount::Kish);
        assert!(c.validate().is_ok());
        for bad in [
            SelectorConfig { rho: 0.0, ..c },
            SelectorConfig { rho: 1.5, ..c },
            SelectorConfig { gamma: -0.1, ..c },
            SelectorConfig { eta: -1.0, ..c },
            SelectorConfig { eta: f64::NAN, ..c },
        ] {
            assert!(
                matches!(bad.validate(), Err(SelectError::Parameter { .. })),
                "{bad:?}"
            );
        }
    }
}
