//! One incoming sample of Fig. 4.2, line 7: (s_t, a_t, r_t, ρ_t), and whether the trajectory
//! ends after it.
//!
//! Fig. 4.2 regresses Monte Carlo returns on the state, so the next state is not needed (the
//! next sample's state is it) and the action does not enter the statistics: the fit is a
//! state-value function V over the abstraction's basis. The action is still checked when given,
//! so a sample meant for another environment is refused.

use skillbus_wire::msg::Action;

use crate::config::check_rho;
use crate::error::{SelectError, all_finite, finite};

/// A sample in full-state coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample<'a> {
    /// s_t, the full state (before any abstraction).
    pub state: &'a [f64],
    /// a_t, if known (checked, not used by the statistics).
    pub action: Option<&'a Action>,
    /// r_t, the reward received after acting in s_t.
    pub reward: f64,
    /// ρ_t; `None` uses the selector's configured constant ρ (seed §4.2.2).
    pub rho: Option<f64>,
    /// The trajectory ends after this sample (goal reached, option terminated, or cut).
    pub end: bool,
}

impl<'a> Sample<'a> {
    /// A sample with no action, the default ρ, not ending the trajectory.
    pub fn new(state: &'a [f64], reward: f64) -> Sample<'a> {
        Sample {
            state,
            action: None,
            reward,
            rho: None,
            end: false,
        }
    }

    pub fn with_action(self, action: &'a Action) -> Sample<'a> {
        Sample {
            action: Some(action),
            ..self
        }
    }

    pub fn with_rho(self, rho: f64) -> Sample<'a> {
        Sample {
            rho: Some(rho),
            ..self
        }
    }

    /// Marks the last sample of its trajectory.
    pub fn ending(self) -> Sample<'a> {
        Sample { end: true, ..self }
    }

    /// Checks the sample against a state of `state_dim` variables and `num_actions` actions;
    /// `at` names its position in errors (e.g. `"step 4 of trajectory t7"`).
    ///
    /// # Errors
    /// Wrong state length, a non-finite state, reward or ρ, ρ outside (0, 1], or a bad action.
    pub fn check(&self, state_dim: usize, num_actions: usize, at: &str) -> Result<(), SelectError> {
        if self.state.len() != state_dim {
            return Err(SelectError::Dimension {
                what: format!("state at {at}"),
                got: self.state.len(),
                expected: state_dim,
            });
        }
        all_finite(|| format!("state at {at}"), self.state)?;
        finite(|| format!("reward at {at}"), self.reward)?;
        if let Some(rho) = self.rho {
            finite(|| format!("rho at {at}"), rho)?;
            check_rho("rho", rho)?;
        }
        match self.action {
            None => Ok(()),
            Some(Action::Discrete(a)) if (*a as usize) < num_actions => Ok(()),
            Some(Action::Discrete(a)) => Err(SelectError::Action(format!(
                "action {a} at {at} out of range: {num_actions} actions"
            ))),
            Some(Action::Continuous(v)) => all_finite(|| format!("action at {at}"), v),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn checks_name_the_problem() {
        let s = [0.0, 1.0];
        assert!(Sample::new(&s, 1.0).check(2, 3, "x").is_ok());
        let e = Sample::new(&s, 1.0).check(3, 3, "step 2").unwrap_err();
        assert!(matches!(
            e,
            SelectError::Dimension {
                got: 2,
                expected: 3,
                ..
            }
        ));
        assert!(e.to_string().contains("step 2"));
        let nan = [0.0, f64::NAN];
        let e = Sample::new(&nan, 1.0).check(2, 3, "s").unwrap_err();
        assert!(e.to_string().contains("state at s[1]"), "{e}");
        assert!(matches!(
            Sample::new(&s, f64::INFINITY).check(2, 3, "s"),
            Err(SelectError::NonFinite { .. })
        ));
        assert!(matches!(
            Sample::new(&s, 0.0).with_rho(f64::NAN).check(2, 3, "s"),
            Err(SelectError::NonFinite { .. })
        ));
        assert!(matches!(
            Sample::new(&s, 0.0).with_rho(0.0).check(2, 3, "s"),
            Err(SelectError::Parameter { name: "rho", .. })
        ));
        let a = Action::Discrete(3);
        assert!(matches!(
            Sample::new(&s, 0.0).with_action(&a).check(2, 3, "s"),
            Err(SelectError::Action(_))
        ));
        let ok = Action::Discrete(2);
        let s1 = Sample::new(&s, 0.0).with_action(&ok).ending();
        assert!(s1.end && s1.check(2, 3, "s").is_ok());
    }
}
