//! TD control over feature vectors: Sarsa(λ) and Watkins's Q(λ) with ε-greedy exploration,
//! one-step and SMDP (option) transitions. Allocation-free per step.
//!
//! Per transition (s, a) → r, s' lasting τ primitive steps (τ = 1 for a primitive action):
//!
//! * δ = r + γ^τ Q(s', a') − Q(s, a) (seed eq. 2.4 and, for options, eq. 2.14), where a' is the
//!   next action (Sarsa) or the greedy one (Watkins); for a terminal s', δ = r − Q(s, a);
//! * w ← w + δ α⊙e (eq. 2.8 with per-feature α_i), then e ← (γλ)^τ e + φ(s') for a' (eq. 2.7),
//!   or e ← φ(s') alone after a Watkins cut (a' not greedy).
//!
//! This is Sutton & Barto's (1998, Fig. 8.8) linear Sarsa(λ) with the trace increment moved to
//! the end of the previous step, which changes nothing. Q(s, a) is always evaluated with the
//! current weights (it is accumulated during the previous update pass).

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::config::{Method, TdConfig};
use super::explore::{self, Choice};
use super::smdp::discount;
use super::traces::{Traces, Visit};
use crate::error::{LearnError, check_len};
use crate::qfunction::QFunction;

#[derive(Debug, Clone, Copy)]
struct Current {
    action: usize,
    /// Q(s, a) under the current weights, if known.
    q_sa: Option<f64>,
}

/// A TD control learner over a fixed number of features and a growable set of actions.
///
/// The caller writes φ of each new state into [`next_features_mut`](Self::next_features_mut),
/// then calls [`begin`](Self::begin) (first state of an episode) or [`step`](Self::step).
#[derive(Debug, Clone)]
pub struct TdControl {
    cfg: TdConfig,
    q: QFunction,
    /// Per-feature step scales from the basis, and α_i = α · scale_i.
    scales: Vec<f64>,
    steps: Vec<f64>,
    max_add: f64,
    max_abs_feature: f64,
    traces: Traces,
    phi: Vec<f64>,
    phi_next: Vec<f64>,
    q_next: Vec<f64>,
    rng: ChaCha8Rng,
    current: Option<Current>,
    /// κ of the next update only: its step moves Q(s, a) a fraction κ of the way to the target
    /// at s itself (δ scaled by κ / Σ α_i φ_i(s)²).
    normalized: Option<f64>,
}

impl TdControl {
    /// A learner with zero weights. `scales[i]` multiplies α for feature i (1 for a uniform
    /// rate); `max_abs_feature` bounds |φ_i| (see [`crate::basis::Basis::max_abs_feature`]).
    ///
    /// # Errors
    /// An invalid configuration, no features, or non-finite/negative scales.
    pub fn new(
        actions: usize,
        scales: Vec<f64>,
        max_abs_feature: f64,
        cfg: TdConfig,
        seed: u64,
    ) -> Result<TdControl, LearnError> {
        cfg.validate()?;
        let features = scales.len();
        if features == 0 {
            return Err(LearnError::Dimension {
                what: "feature step scales",
                got: 0,
                expected: 1,
            });
        }
        if scales.iter().any(|s| !(s.is_finite() && *s >= 0.0)) {
            return Err(LearnError::NonFinite {
                what: "feature step scales",
            });
        }
        let mut t = TdControl {
            cfg,
            q: QFunction::new(features, actions),
            steps: vec![0.0; features],
            scales,
            max_add: 0.0,
            max_abs_feature,
            traces: Traces::new(features, actions),
            phi: vec![0.0; features],
            phi_next: vec![0.0; features],
            q_next: vec![0.0; actions],
            rng: ChaCha8Rng::seed_from_u64(seed),
            current: None,
            normalized: None,
        };
        t.set_alpha(cfg.alpha)?;
        Ok(t)
    }

    pub fn config(&self) -> &TdConfig {
        &self.cfg
    }

    /// Changes α (and every α_i).
    ///
    /// # Errors
    /// α not finite and > 0.
    pub fn set_alpha(&mut self, alpha: f64) -> Result<(), LearnError> {
        TdConfig { alpha, ..self.cfg }.validate()?;
        self.cfg.alpha = alpha;
        for (s, &c) in self.steps.iter_mut().zip(&self.scales) {
            *s = alpha * c;
        }
        let max_step = self.steps.iter().fold(0.0f64, |m, &s| m.max(s));
        self.max_add = max_step * self.max_abs_feature;
        Ok(())
    }

    /// Changes ε.
    ///
    /// # Errors
    /// ε outside [0, 1].
    pub fn set_epsilon(&mut self, epsilon: f64) -> Result<(), LearnError> {
        TdConfig {
            epsilon,
            ..self.cfg
        }
        .validate()?;
        self.cfg.epsilon = epsilon;
        Ok(())
    }

    pub fn features(&self) -> usize {
        self.q.features()
    }

    pub fn actions(&self) -> usize {
        self.q.actions()
    }

    /// α_i per feature.
    pub fn step_sizes(&self) -> &[f64] {
        &self.steps
    }

    pub fn q(&self) -> &QFunction {
        &self.q
    }

    /// Mutable weights; Q(s, a) is re-evaluated at the next step.
    pub fn q_mut(&mut self) -> &mut QFunction {
        if let Some(c) = &mut self.current {
            c.q_sa = None;
        }
        &mut self.q
    }

    /// The exploration RNG (seeded at construction).
    pub fn rng_mut(&mut self) -> &mut ChaCha8Rng {
        &mut self.rng
    }

    /// The buffer to write φ(s') into before [`begin`](Self::begin) or [`step`](Self::step).
    pub fn next_features_mut(&mut self) -> &mut [f64] {
        &mut self.phi_next
    }

    /// φ of the current state (after `begin`/`step`).
    pub fn features_of_current(&self) -> &[f64] {
        &self.phi
    }

    /// Q(s, ·) at the current state as computed by the last `begin`/`step`
    /// (−∞ for masked actions).
    pub fn values(&self) -> &[f64] {
        &self.q_next
    }

    /// Q(s, a) of the current state and action under the current weights.
    pub fn current_value(&self) -> Option<f64> {
        self.current.map(|c| match c.q_sa {
            Some(v) => v,
            None => self.q.value(c.action, &self.phi),
        })
    }

    /// The action being executed, if an episode is running.
    pub fn current_action(&self) -> Option<usize> {
        self.current.map(|c| c.action)
    }

    /// The eligibility traces of `action`, α-scaled (ẽ_i = α_i e_i).
    pub fn traces(&self, action: usize) -> Vec<f64> {
        self.traces.block(action)
    }

    /// Adds an action with weights `w` (use the basis's constant weights for a given initial
    /// value); returns its index. Its trace starts at zero.
    ///
    /// # Errors
    /// `w.len() != features()`.
    pub fn add_action(&mut self, w: &[f64]) -> Result<usize, LearnError> {
        let a = self.q.push_action(w)?;
        self.traces.push_action();
        self.q_next.push(f64::NEG_INFINITY);
        Ok(a)
    }

    fn check_mask(&self, mask: Option<&[bool]>) -> Result<(), LearnError> {
        match mask {
            Some(m) => check_len("action mask", m.len(), self.q.actions()),
            None => Ok(()),
        }
    }

    /// Q(s', ·) for the available actions into `q_next` (−∞ for masked ones).
    /// Any non-finite feature makes every evaluated w·φ non-finite (0·∞ and ∞ − ∞ are NaN), so
    /// checking the few action values guards the weights as well as checking every feature.
    fn evaluate_next(&mut self, mask: Option<&[bool]>) -> Result<(), LearnError> {
        crate::qfunction::values_into(
            self.q.as_slice(),
            self.q.features(),
            &self.phi_next,
            &mut self.q_next,
            mask,
        );
        let bad = self
            .q_next
            .iter()
            .enumerate()
            .any(|(a, v)| !v.is_finite() && mask.is_none_or(|m| m[a]));
        if bad {
            return Err(LearnError::NonFinite {
                what: "action values (features or weights)",
            });
        }
        Ok(())
    }

    fn choose(&mut self, mask: Option<&[bool]>) -> Result<Choice, LearnError> {
        explore::epsilon_greedy(&self.q_next, mask, self.cfg.epsilon, &mut self.rng)
            .ok_or(LearnError::NoActionAvailable)
    }

    /// Starts an episode in the state whose features are in
    /// [`next_features_mut`](Self::next_features_mut): clears the traces, chooses and returns
    /// the first action.
    ///
    /// # Errors
    /// A wrong-length mask, non-finite features (or action values), or no available action.
    pub fn begin(&mut self, mask: Option<&[bool]>) -> Result<usize, LearnError> {
        self.check_mask(mask)?;
        self.evaluate_next(mask)?;
        let c = self.choose(mask)?;
        self.traces.clear();
        std::mem::swap(&mut self.phi, &mut self.phi_next);
        self.traces.visit(Visit {
            action: c.action,
            steps: &self.steps,
            phi: &self.phi,
            kind: self.cfg.traces,
            max_add: self.max_add,
        });
        self.current = Some(Current {
            action: c.action,
            q_sa: Some(self.q_next[c.action]),
        });
        Ok(c.action)
    }

    /// One transition from the current state and action: reward `reward` (the discounted sum
    /// for an option) over `duration` τ ≥ 1 primitive steps into the state whose features are
    /// in [`next_features_mut`](Self::next_features_mut). Returns the next action, or `None`
    /// if that state is terminal (the episode is then over).
    ///
    /// For an episode cut by a step limit (not absorbing), call this with `terminal = false`
    /// and ignore the returned action.
    ///
    /// # Errors
    /// No episode running, τ = 0, a non-finite reward or features, a wrong-length mask, or no
    /// available action (nothing is updated then).
    pub fn step(
        &mut self,
        reward: f64,
        duration: u32,
        terminal: bool,
        mask: Option<&[bool]>,
    ) -> Result<Option<usize>, LearnError> {
        let cur = self.current.ok_or(LearnError::NotStarted)?;
        if duration == 0 {
            return Err(LearnError::Parameter {
                name: "duration",
                value: 0.0,
                reason: "an action lasts at least one step",
            });
        }
        if !reward.is_finite() {
            return Err(LearnError::NonFinite { what: "reward" });
        }
        let scale = self.take_scale();
        let q_sa = match cur.q_sa {
            Some(v) => v,
            None => self.q.value(cur.action, &self.phi),
        };
        if terminal {
            let delta = scale * (reward - q_sa);
            self.traces.update_terminal(self.q.as_mut_slice(), delta);
            self.current = None;
            return Ok(None);
        }
        self.check_mask(mask)?;
        self.evaluate_next(mask)?;
        let c = self.choose(mask)?;
        let target = match self.cfg.method {
            Method::Sarsa => self.q_next[c.action],
            Method::WatkinsQ => c.max,
        };
        let gamma_tau = discount(self.cfg.gamma, duration);
        let delta = scale * (reward + gamma_tau * target - q_sa);
        let decay = if self.cfg.method == Method::WatkinsQ && !c.greedy {
            0.0
        } else {
            discount(self.cfg.gamma * self.cfg.lambda, duration)
        };
        let q_new = self.traces.update(
            self.q.as_mut_slice(),
            delta,
            decay,
            Some(Visit {
                action: c.action,
                steps: &self.steps,
                phi: &self.phi_next,
                kind: self.cfg.traces,
                max_add: self.max_add,
            }),
        );
        std::mem::swap(&mut self.phi, &mut self.phi_next);
        self.current = Some(Current {
            action: c.action,
            q_sa: Some(q_new),
        });
        Ok(Some(c.action))
    }

    /// Makes the next [`step`](Self::step) move Q(s, a) at s a fraction `kappa` of the way
    /// to its target, whatever α is: δ is scaled by κ / Σ α_i φ_i(s)². Exact when the trace
    /// holds s alone (λ = 0, or an action taken once since the traces were cleared, as an
    /// option execution is); with older states in the trace they move too.
    pub fn normalize_next(&mut self, kappa: f64) {
        self.normalized = Some(kappa);
    }

    fn take_scale(&mut self) -> f64 {
        match self.normalized.take() {
            None => 1.0,
            Some(kappa) => {
                let norm: f64 = self
                    .steps
                    .iter()
                    .zip(&self.phi)
                    .map(|(a, p)| a * p * p)
                    .sum();
                if norm > 0.0 { kappa / norm } else { 1.0 }
            }
        }
    }

    /// Abandons the running episode (traces are cleared at the next `begin`).
    pub fn end_episode(&mut self) {
        self.current = None;
        self.normalized = None;
    }
}
