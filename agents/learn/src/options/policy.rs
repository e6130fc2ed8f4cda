//! An option's policy (seed §3.3.1): a value function over the option's own abstraction and
//! Fourier basis, learned by one-step Q-learning (off-policy, so every option can learn from
//! every transition), acting ε-greedily.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use skillbus_wire::msg::LinearPolicy;

use crate::abstraction::AbstractionMap;
use crate::basis::Basis;
use crate::encoder::StateEncoder;
use crate::error::{LearnError, check_len, check_positive, check_range};
use crate::fourier::FourierBasis;
use crate::qfunction::QFunction;
use crate::td::{discount, epsilon_greedy, greedy};

/// Learning parameters of an option policy (seed Table 3.1: α_o = 0.0005, γ = 1, ε_o = 0.01).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OptionPolicyConfig {
    pub alpha: f64,
    pub gamma: f64,
    pub epsilon: f64,
}

impl Default for OptionPolicyConfig {
    fn default() -> OptionPolicyConfig {
        OptionPolicyConfig {
            alpha: 0.0005,
            gamma: 1.0,
            epsilon: 0.01,
        }
    }
}

/// Q over an abstraction's basis with one action per entry of its τ.
#[derive(Debug, Clone)]
pub struct OptionPolicy {
    map: AbstractionMap,
    encoder: StateEncoder<FourierBasis>,
    q: QFunction,
    steps: Vec<f64>,
    cfg: OptionPolicyConfig,
    rng: ChaCha8Rng,
    phi: Vec<f64>,
    phi_next: Vec<f64>,
    values: Vec<f64>,
}

impl OptionPolicy {
    /// Zero weights over `map`'s basis.
    ///
    /// # Errors
    /// α not finite and > 0, γ or ε outside [0, 1], or a bad basis.
    pub fn new(
        map: AbstractionMap,
        cfg: OptionPolicyConfig,
        seed: u64,
    ) -> Result<OptionPolicy, LearnError> {
        check_positive("alpha", cfg.alpha)?;
        check_range("gamma", cfg.gamma, 0.0, 1.0)?;
        check_range("epsilon", cfg.epsilon, 0.0, 1.0)?;
        let actions = map.actions().len();
        let encoder = StateEncoder::with_abstraction(map.clone())?;
        let b = encoder.basis();
        let steps = (0..b.len()).map(|i| cfg.alpha * b.step_scale(i)).collect();
        let f = b.len();
        Ok(OptionPolicy {
            q: QFunction::new(f, actions),
            steps,
            cfg,
            rng: ChaCha8Rng::seed_from_u64(seed),
            phi: vec![0.0; f],
            phi_next: vec![0.0; f],
            values: vec![0.0; actions],
            encoder,
            map,
        })
    }

    pub fn abstraction(&self) -> &AbstractionMap {
        &self.map
    }

    pub fn config(&self) -> &OptionPolicyConfig {
        &self.cfg
    }

    pub fn q(&self) -> &QFunction {
        &self.q
    }

    pub fn q_mut(&mut self) -> &mut QFunction {
        &mut self.q
    }

    /// Q(state, ·) over the local actions.
    ///
    /// # Errors
    /// A bad state.
    pub fn values(&mut self, state: &[f64]) -> Result<&[f64], LearnError> {
        self.encoder
            .encode_into(state, &mut self.phi, &mut self.rng)?;
        self.q.values_into(&self.phi, &mut self.values);
        Ok(&self.values)
    }

    /// The ε-greedy primitive action at `state`.
    ///
    /// # Errors
    /// A bad state.
    pub fn act(&mut self, state: &[f64]) -> Result<u32, LearnError> {
        self.values(state)?;
        let c = epsilon_greedy(&self.values, None, self.cfg.epsilon, &mut self.rng)
            .ok_or(LearnError::NoActionAvailable)?;
        Ok(self.map.actions()[c.action])
    }

    /// The greedy primitive action at `state` (ties broken by the policy's RNG).
    ///
    /// # Errors
    /// A bad state.
    pub fn greedy(&mut self, state: &[f64]) -> Result<u32, LearnError> {
        self.values(state)?;
        let c = greedy(&self.values, None, &mut self.rng).ok_or(LearnError::NoActionAvailable)?;
        Ok(self.map.actions()[c.action])
    }

    /// One Q-learning update from (state, primitive action, option reward, next state):
    /// Q(s, a) += α_i [r + γ max_b Q(s', b) − Q(s, a)] φ_i(s), with no bootstrap when
    /// `terminal` (for the option: its target reached or the episode over). Returns false,
    /// changing nothing, when τ does not contain the action.
    ///
    /// # Errors
    /// A bad state or a non-finite reward.
    pub fn learn(
        &mut self,
        state: &[f64],
        action: u32,
        reward: f64,
        next_state: &[f64],
        terminal: bool,
    ) -> Result<bool, LearnError> {
        self.learn_smdp(state, action, reward, 1, next_state, terminal)
    }

    /// [`learn`](Self::learn) for a transition lasting `duration` steps with discounted reward
    /// `reward` (γ^τ bootstrap, seed eq. 2.14).
    ///
    /// # Errors
    /// As [`learn`](Self::learn).
    pub fn learn_smdp(
        &mut self,
        state: &[f64],
        action: u32,
        reward: f64,
        duration: u32,
        next_state: &[f64],
        terminal: bool,
    ) -> Result<bool, LearnError> {
        if self.map.local(action).is_none() {
            return Ok(false);
        }
        let mut phi = std::mem::take(&mut self.phi);
        let mut phi_next = std::mem::take(&mut self.phi_next);
        let encoded = self.encode_into(state, &mut phi).and_then(|()| {
            if terminal {
                Ok(())
            } else {
                self.encode_into(next_state, &mut phi_next)
            }
        });
        let learned = encoded.and_then(|()| {
            self.learn_encoded(
                &phi,
                (!terminal).then_some(&phi_next[..]),
                action,
                reward,
                duration,
            )
        });
        self.phi = phi;
        self.phi_next = phi_next;
        learned
    }

    /// φ(state) over this policy's abstraction and basis into `out` (`out.len()` = number of
    /// features). Encoding advances the RNG only for random features.
    ///
    /// # Errors
    /// A bad state.
    pub fn encode_into(&mut self, state: &[f64], out: &mut [f64]) -> Result<(), LearnError> {
        self.encoder.encode_into(state, out, &mut self.rng)
    }

    /// [`learn_smdp`](Self::learn_smdp) from features already computed by
    /// [`encode_into`](Self::encode_into) (this policy's or an identical deterministic
    /// abstraction's): φ(s), and φ(s′) unless the transition is terminal.
    ///
    /// # Errors
    /// A non-finite reward, or feature vectors of the wrong length.
    pub fn learn_encoded(
        &mut self,
        phi: &[f64],
        phi_next: Option<&[f64]>,
        action: u32,
        reward: f64,
        duration: u32,
    ) -> Result<bool, LearnError> {
        let Some(local) = self.map.local(action) else {
            return Ok(false);
        };
        if !reward.is_finite() {
            return Err(LearnError::NonFinite { what: "reward" });
        }
        let f = self.steps.len();
        for v in std::iter::once(phi).chain(phi_next) {
            check_len("features", v.len(), f)?;
        }
        let bootstrap = match phi_next {
            None => 0.0,
            Some(next) => {
                self.q.values_into(next, &mut self.values);
                let max = self
                    .values
                    .iter()
                    .copied()
                    .fold(f64::NEG_INFINITY, f64::max);
                discount(self.cfg.gamma, duration) * max
            }
        };
        let delta = reward + bootstrap - self.q.value(local, phi);
        for ((w, &s), &p) in self
            .q
            .weights_mut(local)
            .iter_mut()
            .zip(&self.steps)
            .zip(phi)
        {
            *w += delta * s * p;
        }
        Ok(true)
    }

    /// The weights in wire form.
    pub fn to_policy(&self) -> LinearPolicy {
        self.q.to_policy(self.encoder.basis().spec())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use skillbus_wire::msg::{Abstraction, FourierKind, FourierSpec, StateFeature};

    fn policy() -> OptionPolicy {
        let abs = Abstraction {
            name: "x".into(),
            features: vec![StateFeature::Var(0)],
            bounds: vec![(0.0, 1.0)],
            actions: Some(vec![2, 0]),
            fourier: FourierSpec {
                order: 1,
                kind: FourierKind::Full,
            },
        };
        let map = AbstractionMap::new(&abs, 2, 3).unwrap();
        OptionPolicy::new(
            map,
            OptionPolicyConfig {
                alpha: 0.5,
                gamma: 0.5,
                epsilon: 0.0,
            },
            1,
        )
        .unwrap()
    }

    #[test]
    fn learning_from_shared_features_is_the_same_update() {
        let (mut a, mut b) = (policy(), policy());
        let steps = [
            ([0.1, 0.0], 2, -1.0, [0.3, 0.0], false),
            ([0.3, 0.0], 0, -5.0, [0.6, 0.0], false),
            ([0.6, 0.0], 2, 10.0, [0.9, 0.0], true),
        ];
        let (mut phi, mut next) = (vec![0.0; 2], vec![0.0; 2]);
        for (s, act, r, s2, terminal) in steps {
            assert!(a.learn(&s, act, r, &s2, terminal).unwrap());
            b.encode_into(&s, &mut phi).unwrap();
            b.encode_into(&s2, &mut next).unwrap();
            let n = (!terminal).then_some(&next[..]);
            assert!(b.learn_encoded(&phi, n, act, r, 1).unwrap());
        }
        assert_eq!(a.q().weights(0), b.q().weights(0));
        assert_eq!(a.q().weights(1), b.q().weights(1));
        assert!(b.learn_encoded(&phi[..1], None, 0, 1.0, 1).is_err());
        assert!(!b.learn_encoded(&phi, None, 1, 1.0, 1).unwrap(), "not in τ");
    }

    #[test]
    fn per_feature_rates_are_alpha_over_the_coefficient_norm() {
        // Order 2 over one variable: c = 0, 1, 2, so α_i = α, α, α/2 (Konidaris & Osentoski
        // 2008, as the task learner). At x = 0 every φ_i = 1: one terminal update with r = 8
        // from zero weights gives w_i = α_i · 8.
        let abs = Abstraction {
            name: "x".into(),
            features: vec![StateFeature::Var(0)],
            bounds: vec![(0.0, 1.0)],
            actions: None,
            fourier: FourierSpec {
                order: 2,
                kind: FourierKind::Full,
            },
        };
        let map = AbstractionMap::new(&abs, 1, 1).unwrap();
        let cfg = OptionPolicyConfig {
            alpha: 0.25,
            gamma: 1.0,
            epsilon: 0.0,
        };
        let mut p = OptionPolicy::new(map, cfg, 1).unwrap();
        assert!(p.learn(&[0.0], 0, 8.0, &[0.0], true).unwrap());
        assert_eq!(p.q().weights(0), &[2.0, 2.0, 1.0]);
    }

    #[test]
    fn q_learning_update_by_hand() {
        let mut p = policy();
        // φ(x) = (1, cos πx); at x = 0: (1, 1); at x = 0.5: (1, 0). α_i = (0.5, 0.5).
        p.q_mut().weights_mut(1).copy_from_slice(&[2.0, 0.0]); // local 1 = primitive 0
        // Update local 0 (primitive 2) from x = 0 with r = 1 into x = 0.5:
        // max Q(s', ·) = 2, δ = 1 + 0.5·2 − 0 = 2 → w = 0.5·2·(1, 1) = (1, 1).
        assert!(p.learn(&[0.0, 9.0], 2, 1.0, &[0.5, 9.0], false).unwrap());
        assert_eq!(p.q().weights(0), &[1.0, 1.0]);
        // Terminal: no bootstrap. δ = 0 − Q(s, local 0) at x = 0.5 = 0 − 1 = −1 → w = (0.5, 1).
        assert!(p.learn(&[0.5, 0.0], 2, 0.0, &[0.0, 0.0], true).unwrap());
        assert_eq!(p.q().weights(0), &[0.5, 1.0]);
        // Primitive 1 is not in τ: ignored.
        assert!(!p.learn(&[0.5, 0.0], 1, 5.0, &[0.0, 0.0], true).unwrap());
        // Greedy at x = 0: Q = (1.5, 2) → local 1 = primitive 0.
        assert_eq!(p.greedy(&[0.0, 0.0]).unwrap(), 0);
        assert_eq!(p.act(&[0.0, 0.0]).unwrap(), 0);
        assert_eq!(p.to_policy().weights.len(), 2);
    }
}
