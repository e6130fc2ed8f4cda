//! When to act on a ranking (seed §4.2.2): commit to an abstraction once at least k episodes
//! were seen and the confidence is at least 95 %; later switch only to an abstraction that
//! reaches at least 95 % itself.

use crate::error::SelectError;
use crate::ranking::Ranking;

/// The thresholds of the rule.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DecisionRule {
    /// Episodes (finished sample trajectories) needed before committing (seed: 5).
    pub min_episodes: u64,
    /// Posterior the best abstraction needs for the first commitment (seed: 0.95).
    pub commit_confidence: f64,
    /// Posterior a different abstraction needs to replace the committed one (seed: 0.95).
    pub switch_confidence: f64,
}

impl Default for DecisionRule {
    fn default() -> Self {
        DecisionRule {
            min_episodes: 5,
            commit_confidence: 0.95,
            switch_confidence: 0.95,
        }
    }
}

impl DecisionRule {
    /// Checks that both confidences are probabilities.
    ///
    /// # Errors
    /// [`SelectError::Parameter`] for a confidence outside `[0, 1]`.
    pub fn validate(&self) -> Result<(), SelectError> {
        for (name, value) in [
            ("commit_confidence", self.commit_confidence),
            ("switch_confidence", self.switch_confidence),
        ] {
            if !(value.is_finite() && (0.0..=1.0).contains(&value)) {
                return Err(SelectError::Parameter {
                    name,
                    value,
                    reason: "must be in [0, 1]",
                });
            }
        }
        Ok(())
    }
}

/// What to do after a ranking.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Decision {
    /// Not committed yet: too few episodes or not confident enough.
    Wait,
    /// First commitment to this library index.
    Commit(usize),
    /// Stay with the committed abstraction.
    Keep(usize),
    /// Replace the committed abstraction.
    Switch { from: usize, to: usize },
}

/// The rule applied over time: remembers the committed abstraction.
#[derive(Debug, Clone, PartialEq)]
pub struct Commitment {
    rule: DecisionRule,
    current: Option<usize>,
}

impl Commitment {
    /// Nothing committed yet.
    ///
    /// # Errors
    /// As [`DecisionRule::validate`].
    pub fn new(rule: DecisionRule) -> Result<Commitment, SelectError> {
        rule.validate()?;
        Ok(Commitment {
            rule,
            current: None,
        })
    }

    pub fn rule(&self) -> &DecisionRule {
        &self.rule
    }

    /// The committed library index, if any.
    pub fn current(&self) -> Option<usize> {
        self.current
    }

    /// Applies the rule to a new ranking of the same library.
    pub fn update(&mut self, ranking: &Ranking) -> Decision {
        let best = ranking.best();
        let confidence = ranking.confidence();
        match self.current {
            None => {
                if ranking.trajectories >= self.rule.min_episodes
                    && confidence >= self.rule.commit_confidence
                {
                    self.current = Some(best);
                    Decision::Commit(best)
                } else {
                    Decision::Wait
                }
            }
            Some(cur) if cur != best && confidence >= self.rule.switch_confidence => {
                self.current = Some(best);
                Decision::Switch {
                    from: cur,
                    to: best,
                }
            }
            Some(cur) => Decision::Keep(cur),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fit::Fit;
    use crate::posterior::Prior;

    fn ranking(bics: &[f64], trajectories: u64) -> Ranking {
        let fits = bics
            .iter()
            .enumerate()
            .map(|(i, &bic)| {
                let f = Fit {
                    weights: vec![],
                    error: 1.0,
                    error_raw: 1.0,
                    error_tolerance: 0.0,
                    floored: false,
                    ln_beta: 0.0,
                    log_likelihood: bic,
                    log_likelihood_full: bic,
                    bic,
                    samples: 10,
                    effective_samples: 10.0,
                    parameters: 1,
                };
                (format!("a{i}"), 1, Ok(f))
            })
            .collect();
        Ranking::new(fits, &Prior::Uniform, 10, trajectories).unwrap()
    }

    #[test]
    fn commits_after_k_confident_episodes_and_switches_only_when_confident() {
        let mut c = Commitment::new(DecisionRule::default()).unwrap();
        // Confident but too few episodes.
        assert_eq!(c.update(&ranking(&[0.0, -10.0], 4)), Decision::Wait);
        // Enough episodes, not confident (posterior 0.5).
        assert_eq!(c.update(&ranking(&[0.0, 0.0], 5)), Decision::Wait);
        // exp(-3) ≈ 0.0498 → P(a0) ≈ 0.9526 ≥ 0.95.
        assert_eq!(c.update(&ranking(&[0.0, -3.0], 5)), Decision::Commit(0));
        // a1 now ahead at ≈ 0.88: not enough to switch.
        assert_eq!(c.update(&ranking(&[-2.0, 0.0], 6)), Decision::Keep(0));
        assert_eq!(
            c.update(&ranking(&[-4.0, 0.0], 7)),
            Decision::Switch { from: 0, to: 1 }
        );
        assert_eq!(c.current(), Some(1));
        assert_eq!(c.update(&ranking(&[-4.0, 0.0], 8)), Decision::Keep(1));
        let bad = DecisionRule {
            commit_confidence: 1.5,
            ..DecisionRule::default()
        };
        assert!(Commitment::new(bad).is_err());
    }
}
