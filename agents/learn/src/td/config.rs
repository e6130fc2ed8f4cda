//! Parameters of TD control: the method (Sarsa or Watkins Q), α, γ, λ, ε and the trace kind.

use crate::error::{LearnError, check_positive, check_range};

/// Which control algorithm.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// Sarsa(λ): the target uses the action actually chosen next (on-policy).
    Sarsa,
    /// Watkins's Q(λ): the target uses the greedy value; traces are cut after an exploratory
    /// (non-greedy) action.
    WatkinsQ,
}

/// How a visited feature enters its eligibility trace.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TraceKind {
    /// e ← γλ e + φ (seed eq. 2.7).
    Accumulating,
    /// e_i ← φ_i for every feature active in the visited state (φ_i ≠ 0), of the action taken;
    /// inactive features and other actions decay as usual. With one-hot features this is the
    /// classical replacing trace (e = 1 for the visited pair).
    Replacing,
}

/// TD control parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TdConfig {
    pub method: Method,
    /// Base learning rate α; feature i uses α·(basis step scale), e.g. α/‖c_i‖ for Fourier.
    pub alpha: f64,
    /// Discount γ ∈ [0, 1].
    pub gamma: f64,
    /// Trace decay λ ∈ [0, 1] (0: one-step updates).
    pub lambda: f64,
    /// Exploration rate ε ∈ [0, 1].
    pub epsilon: f64,
    pub traces: TraceKind,
}

impl TdConfig {
    /// Sarsa(λ) with accumulating traces.
    pub fn sarsa(alpha: f64, gamma: f64, lambda: f64, epsilon: f64) -> TdConfig {
        TdConfig {
            method: Method::Sarsa,
            alpha,
            gamma,
            lambda,
            epsilon,
            traces: TraceKind::Accumulating,
        }
    }

    /// Watkins's Q(λ) with accumulating traces.
    pub fn watkins(alpha: f64, gamma: f64, lambda: f64, epsilon: f64) -> TdConfig {
        TdConfig {
            method: Method::WatkinsQ,
            ..TdConfig::sarsa(alpha, gamma, lambda, epsilon)
        }
    }

    /// The same with another trace kind.
    #[must_use]
    pub fn with_traces(self, traces: TraceKind) -> TdConfig {
        TdConfig { traces, ..self }
    }

    /// Checks every parameter.
    ///
    /// # Errors
    /// α not finite and > 0, or γ, λ, ε outside [0, 1].
    pub fn validate(&self) -> Result<(), LearnError> {
        check_positive("alpha", self.alpha)?;
        check_range("gamma", self.gamma, 0.0, 1.0)?;
        check_range("lambda", self.lambda, 0.0, 1.0)?;
        check_range("epsilon", self.epsilon, 0.0, 1.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn validates() {
        assert!(TdConfig::sarsa(0.001, 1.0, 0.9, 0.01).validate().is_ok());
        assert!(TdConfig::sarsa(0.0, 1.0, 0.9, 0.01).validate().is_err());
        assert!(TdConfig::sarsa(0.1, 1.1, 0.9, 0.01).validate().is_err());
        assert!(
            TdConfig::watkins(0.1, 1.0, f64::NAN, 0.01)
                .validate()
                .is_err()
        );
        let e = TdConfig::sarsa(0.1, 1.0, 0.5, 2.0).validate().unwrap_err();
        assert!(e.to_string().contains("epsilon"));
    }
}
