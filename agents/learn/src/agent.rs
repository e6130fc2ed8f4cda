//! A TD control agent on raw states: a [`StateEncoder`] (optional abstraction + basis) in front
//! of [`TdControl`], with a seeded RNG for exploration and one for random abstract features.
//!
//! ```
//! use skillbus_wire::msg::{FourierKind, FourierSpec};
//! use skillbus_learn::{Agent, FourierBasis, TdConfig};
//!
//! let spec = FourierSpec { order: 4, kind: FourierKind::Full };
//! let basis = FourierBasis::new(spec, vec![(0.0, 1.0), (0.0, 1.0), (-1.0, 1.0), (-1.0, 1.0)])?;
//! let mut agent = Agent::new(basis, 5, TdConfig::sarsa(0.001, 1.0, 0.0, 0.01), 42)?;
//! let mut a = agent.begin(&[0.2, 0.9, 0.0, 0.0])?;
//! // ... execute `a`, observe reward and next state ...
//! if let Some(next) = agent.step(-1.0, &[0.21, 0.9, 0.05, 0.0], false)? {
//!     a = next;
//! }
//! # let _ = a;
//! # Ok::<(), skillbus_learn::LearnError>(())
//! ```

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use skillbus_wire::msg::LinearPolicy;

use crate::abstraction::AbstractionMap;
use crate::basis::Basis;
use crate::encoder::StateEncoder;
use crate::error::LearnError;
use crate::fourier::FourierBasis;
use crate::qfunction::QFunction;
use crate::td::{TdConfig, TdControl, greedy};

/// A linear TD control agent: Sarsa(λ) or Watkins's Q(λ) over a basis, on raw states.
#[derive(Debug, Clone)]
pub struct Agent<B> {
    encoder: StateEncoder<B>,
    control: TdControl,
    feature_rng: ChaCha8Rng,
    query: Vec<f64>,
}

impl<B: Basis> Agent<B> {
    /// An agent over `basis` (states go to it directly) with `actions` actions and zero
    /// weights. `seed` seeds exploration (and random abstract features, on another stream).
    ///
    /// # Errors
    /// An invalid configuration.
    pub fn new(basis: B, actions: usize, cfg: TdConfig, seed: u64) -> Result<Agent<B>, LearnError> {
        Agent::from_encoder(StateEncoder::new(basis), actions, cfg, seed)
    }

    /// An agent over an encoder.
    ///
    /// # Errors
    /// An invalid configuration.
    pub fn from_encoder(
        encoder: StateEncoder<B>,
        actions: usize,
        cfg: TdConfig,
        seed: u64,
    ) -> Result<Agent<B>, LearnError> {
        let b = encoder.basis();
        let scales = (0..b.len()).map(|i| b.step_scale(i)).collect();
        let control = TdControl::new(actions, scales, b.max_abs_feature(), cfg, seed)?;
        let mut feature_rng = ChaCha8Rng::seed_from_u64(seed);
        feature_rng.set_stream(1);
        Ok(Agent {
            query: vec![0.0; encoder.len()],
            encoder,
            control,
            feature_rng,
        })
    }

    pub fn encoder(&self) -> &StateEncoder<B> {
        &self.encoder
    }

    pub fn control(&self) -> &TdControl {
        &self.control
    }

    /// The learner itself (α, ε, weights, traces).
    pub fn control_mut(&mut self) -> &mut TdControl {
        &mut self.control
    }

    pub fn q(&self) -> &QFunction {
        self.control.q()
    }

    pub fn actions(&self) -> usize {
        self.control.actions()
    }

    /// Starts an episode in `state`; returns the first action.
    ///
    /// # Errors
    /// A bad state (dimension, non-finite).
    pub fn begin(&mut self, state: &[f64]) -> Result<usize, LearnError> {
        self.begin_masked(state, None)
    }

    /// [`begin`](Self::begin) choosing only among actions with `mask[a]`.
    ///
    /// # Errors
    /// A bad state or mask, or no action available.
    pub fn begin_masked(
        &mut self,
        state: &[f64],
        mask: Option<&[bool]>,
    ) -> Result<usize, LearnError> {
        self.encoder.encode_into(
            state,
            self.control.next_features_mut(),
            &mut self.feature_rng,
        )?;
        self.control.begin(mask)
    }

    /// One primitive transition: `reward` into `next_state`. Returns the next action, or
    /// `None` when `terminal`. On a step-limit cut pass `terminal = false` (the update then
    /// bootstraps) and ignore the action.
    ///
    /// # Errors
    /// No episode running, a bad state or a non-finite reward (nothing is updated then).
    pub fn step(
        &mut self,
        reward: f64,
        next_state: &[f64],
        terminal: bool,
    ) -> Result<Option<usize>, LearnError> {
        self.step_smdp(reward, 1, next_state, terminal, None)
    }

    /// One SMDP transition (seed eq. 2.14): `reward` is the discounted reward accumulated over
    /// `duration` primitive steps (see [`crate::td::SmdpReturn`]); the next action is chosen
    /// among those with `mask[a]`.
    ///
    /// # Errors
    /// As [`step`](Self::step), plus τ = 0, a bad mask, or no action available.
    pub fn step_smdp(
        &mut self,
        reward: f64,
        duration: u32,
        next_state: &[f64],
        terminal: bool,
        mask: Option<&[bool]>,
    ) -> Result<Option<usize>, LearnError> {
        if self.control.current_action().is_none() {
            return Err(LearnError::NotStarted);
        }
        if !terminal {
            self.encoder.encode_into(
                next_state,
                self.control.next_features_mut(),
                &mut self.feature_rng,
            )?;
        }
        self.control.step(reward, duration, terminal, mask)
    }

    /// φ(state) into `out` (`out.len()` = number of features), without learning.
    ///
    /// # Errors
    /// A bad state.
    pub fn encode_into(&mut self, state: &[f64], out: &mut [f64]) -> Result<(), LearnError> {
        self.encoder.encode_into(state, out, &mut self.feature_rng)
    }

    /// Q(state, ·), without learning.
    ///
    /// # Errors
    /// A bad state.
    pub fn values(&mut self, state: &[f64]) -> Result<Vec<f64>, LearnError> {
        self.encoder
            .encode_into(state, &mut self.query, &mut self.feature_rng)?;
        Ok(self.control.q().values(&self.query))
    }

    /// A greedy action at `state` among those with `mask[a]` (ties broken by the agent's RNG).
    ///
    /// # Errors
    /// A bad state, or no action available.
    pub fn greedy(&mut self, state: &[f64], mask: Option<&[bool]>) -> Result<usize, LearnError> {
        let q = self.values(state)?;
        greedy(&q, mask, self.control.rng_mut())
            .map(|c| c.action)
            .ok_or(LearnError::NoActionAvailable)
    }

    /// Adds an action whose Q equals `initial_value` everywhere (the basis's constant feature
    /// carries it); returns its index.
    ///
    /// # Errors
    /// A basis that cannot represent a constant.
    pub fn add_action(&mut self, initial_value: f64) -> Result<usize, LearnError> {
        let w =
            self.encoder
                .basis()
                .constant_weights(initial_value)
                .ok_or(LearnError::Parameter {
                    name: "initial_value",
                    value: initial_value,
                    reason: "the basis has no constant feature",
                })?;
        self.control.add_action(&w)
    }
}

impl Agent<FourierBasis> {
    /// An agent learning over an abstraction: its σ and Fourier basis, one action per entry of
    /// its τ (local action `k` is primitive `map.actions()[k]`).
    ///
    /// # Errors
    /// An invalid configuration or basis.
    pub fn with_abstraction(
        map: AbstractionMap,
        cfg: TdConfig,
        seed: u64,
    ) -> Result<Agent<FourierBasis>, LearnError> {
        let actions = map.actions().len();
        Agent::from_encoder(StateEncoder::with_abstraction(map)?, actions, cfg, seed)
    }

    /// The weights in wire form.
    pub fn to_policy(&self) -> LinearPolicy {
        self.q().to_policy(self.encoder.basis().spec())
    }

    /// Replaces the weights with `policy`'s (same basis and action count).
    ///
    /// # Errors
    /// A different basis spec or shape.
    pub fn load_policy(&mut self, policy: &LinearPolicy) -> Result<(), LearnError> {
        let expected = self.encoder.basis().spec();
        if policy.fourier != expected {
            return Err(LearnError::PolicyBasis {
                got: policy.fourier,
                expected,
            });
        }
        let q = QFunction::from_policy(policy, self.encoder.len())?;
        if q.actions() != self.actions() {
            return Err(LearnError::Dimension {
                what: "policy actions",
                got: q.actions(),
                expected: self.actions(),
            });
        }
        self.control
            .q_mut()
            .as_mut_slice()
            .copy_from_slice(q.as_slice());
        Ok(())
    }
}
