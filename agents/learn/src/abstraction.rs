//! Abstractions as maps (seed §4.1): σ computes the abstract features from the full state, τ
//! restricts the actions; built from the wire form [`skillbus_wire::msg::Abstraction`].

use rand::Rng;
use skillbus_wire::msg::{Abstraction, FourierSpec, StateFeature};

use crate::error::{LearnError, check_finite, check_len};
use crate::fourier::FourierBasis;

/// Deepest nesting of [`StateFeature::Gated`] accepted (the Playroom needs 2); deeper wire
/// features are refused rather than recursed into.
pub const MAX_GATE_DEPTH: usize = 8;

/// One resolved abstract feature.
#[derive(Debug, Clone, PartialEq)]
enum Feature {
    Var(usize),
    Diff(usize, usize),
    Random,
    /// `inner` while `low <= state[var] <= high`, `otherwise` elsewhere.
    Gated {
        inner: Box<Feature>,
        var: usize,
        low: f64,
        high: f64,
        otherwise: f64,
    },
}

impl Feature {
    fn eval<R: Rng + ?Sized>(&self, state: &[f64], rng: &mut R) -> f64 {
        match self {
            Feature::Var(i) => state[*i],
            Feature::Diff(a, b) => state[*a] - state[*b],
            Feature::Random => rng.random::<f64>(),
            Feature::Gated {
                inner,
                var,
                low,
                high,
                otherwise,
            } => {
                // Evaluated first so a gated `Random` draws whether or not the gate is open.
                let value = inner.eval(state, rng);
                if (*low..=*high).contains(&state[*var]) {
                    value
                } else {
                    *otherwise
                }
            }
        }
    }
}

/// A validated abstraction over a state of known dimension and a known number of actions.
#[derive(Debug, Clone, PartialEq)]
pub struct AbstractionMap {
    name: String,
    features: Vec<Feature>,
    bounds: Vec<(f64, f64)>,
    /// τ: the primitive actions allowed, in the order of the abstraction's local indices.
    actions: Vec<u32>,
    state_dim: usize,
    fourier: FourierSpec,
}

impl AbstractionMap {
    /// Resolves `abs` against a state of `state_dim` variables and `num_actions` primitive
    /// actions.
    ///
    /// # Errors
    /// A feature naming a variable outside the state, a gate with non-finite or inverted
    /// limits, a non-finite `otherwise`, gates nested deeper than [`MAX_GATE_DEPTH`], a bounds
    /// count different from the feature count, bad bounds, an action out of range, repeated or
    /// an empty action subset.
    pub fn new(
        abs: &Abstraction,
        state_dim: usize,
        num_actions: usize,
    ) -> Result<AbstractionMap, LearnError> {
        let bad = |reason: String| LearnError::Abstraction {
            name: abs.name.clone(),
            reason,
        };
        if abs.bounds.len() != abs.features.len() {
            return Err(bad(format!(
                "{} bounds for {} features",
                abs.bounds.len(),
                abs.features.len()
            )));
        }
        let features = abs
            .features
            .iter()
            .enumerate()
            .map(|(index, f)| {
                resolve(f, state_dim, 0).map_err(|r| bad(format!("feature {index}: {r}")))
            })
            .collect::<Result<Vec<_>, LearnError>>()?;
        for (index, &(low, high)) in abs.bounds.iter().enumerate() {
            if !(low.is_finite() && high.is_finite() && low <= high) {
                return Err(bad(format!(
                    "bounds of feature {index} must be finite with low <= high, got ({low}, {high})"
                )));
            }
        }
        let actions = match &abs.actions {
            None => (0..num_actions as u32).collect(),
            Some(list) => {
                if list.is_empty() {
                    return Err(bad("empty action subset".to_owned()));
                }
                for (k, &a) in list.iter().enumerate() {
                    if a as usize >= num_actions {
                        return Err(bad(format!(
                            "action {a} out of range: {num_actions} actions"
                        )));
                    }
                    if list[..k].contains(&a) {
                        return Err(bad(format!("action {a} listed twice")));
                    }
                }
                list.clone()
            }
        };
        if actions.is_empty() {
            return Err(bad("no actions".to_owned()));
        }
        Ok(AbstractionMap {
            name: abs.name.clone(),
            features,
            bounds: abs.bounds.clone(),
            actions,
            state_dim,
            fourier: abs.fourier,
        })
    }

    /// Whether σ draws random values (a `Random` feature, gated or not): then two encodings of
    /// one state differ, and the map's RNG advances with each.
    pub fn is_random(&self) -> bool {
        fn random(f: &Feature) -> bool {
            match f {
                Feature::Random => true,
                Feature::Gated { inner, .. } => random(inner),
                Feature::Var(_) | Feature::Diff(..) => false,
            }
        }
        self.features.iter().any(random)
    }

    pub fn name(&self) -> &str {
        &self.name
    }

    /// Number of abstract features (the inputs of its basis).
    pub fn inputs(&self) -> usize {
        self.features.len()
    }

    /// Dimension of the full state it reads.
    pub fn state_dim(&self) -> usize {
        self.state_dim
    }

    /// Declared bounds of each abstract feature.
    pub fn bounds(&self) -> &[(f64, f64)] {
        &self.bounds
    }

    /// τ: the allowed primitive actions; local action `k` is `actions()[k]`.
    pub fn actions(&self) -> &[u32] {
        &self.actions
    }

    /// The primitive action of local action `local`.
    pub fn primitive(&self, local: usize) -> Option<u32> {
        self.actions.get(local).copied()
    }

    /// The local index of a primitive action, if τ allows it.
    pub fn local(&self, primitive: u32) -> Option<usize> {
        self.actions.iter().position(|&a| a == primitive)
    }

    pub fn fourier(&self) -> FourierSpec {
        self.fourier
    }

    /// The abstraction's Fourier basis over its feature bounds.
    ///
    /// # Errors
    /// As [`FourierBasis::new`].
    pub fn basis(&self) -> Result<FourierBasis, LearnError> {
        FourierBasis::new(self.fourier, self.bounds.clone())
    }

    /// σ(state) into `out` (`out.len() == inputs()`); `Random` features draw a uniform value
    /// in `[0, 1)` from `rng` (as the wire type documents; their declared bounds then scale it
    /// like any other feature).
    ///
    /// # Errors
    /// A state of the wrong dimension or with a non-finite value.
    pub fn map_into<R: Rng + ?Sized>(
        &self,
        state: &[f64],
        out: &mut [f64],
        rng: &mut R,
    ) -> Result<(), LearnError> {
        check_len("state", state.len(), self.state_dim)?;
        check_len("abstract feature buffer", out.len(), self.features.len())?;
        check_finite("state", state)?;
        for (o, f) in out.iter_mut().zip(&self.features) {
            *o = f.eval(state, rng);
        }
        Ok(())
    }

    /// σ(state) as a new vector.
    ///
    /// # Errors
    /// As [`AbstractionMap::map_into`].
    pub fn map<R: Rng + ?Sized>(&self, state: &[f64], rng: &mut R) -> Result<Vec<f64>, LearnError> {
        let mut out = vec![0.0; self.features.len()];
        self.map_into(state, &mut out, rng)?;
        Ok(out)
    }
}

/// Resolves one wire feature at gate depth `depth`; the error is the reason alone.
fn resolve(f: &StateFeature, state_dim: usize, depth: usize) -> Result<Feature, String> {
    let var = |i: u32| -> Result<usize, String> {
        let i = i as usize;
        if i < state_dim {
            Ok(i)
        } else {
            Err(format!(
                "uses state variable {i}, the state has {state_dim}"
            ))
        }
    };
    Ok(match f {
        StateFeature::Var(i) => Feature::Var(var(*i)?),
        StateFeature::Diff(a, b) => Feature::Diff(var(*a)?, var(*b)?),
        StateFeature::Random => Feature::Random,
        StateFeature::Gated {
            feature,
            var: v,
            low,
            high,
            otherwise,
        } => {
            if depth >= MAX_GATE_DEPTH {
                return Err(format!("gates nested deeper than {MAX_GATE_DEPTH}"));
            }
            if !(low.is_finite() && high.is_finite() && low <= high) {
                return Err(format!(
                    "gate on state variable {v} must have finite limits with low <= high, got [{low}, {high}]"
                ));
            }
            if !otherwise.is_finite() {
                return Err(format!(
                    "gate on state variable {v} has a non-finite otherwise value"
                ));
            }
            Feature::Gated {
                var: var(*v)?,
                inner: Box::new(resolve(feature, state_dim, depth + 1)?),
                low: *low,
                high: *high,
                otherwise: *otherwise,
            }
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use skillbus_wire::msg::FourierKind;

    fn abs(features: Vec<StateFeature>, actions: Option<Vec<u32>>) -> Abstraction {
        Abstraction {
            name: "a".into(),
            bounds: vec![(-2.0, 2.0); features.len()],
            features,
            actions,
            fourier: FourierSpec {
                order: 2,
                kind: FourierKind::Full,
            },
        }
    }

    #[test]
    fn maps_vars_differences_and_random() {
        let a = abs(
            vec![
                StateFeature::Var(2),
                StateFeature::Diff(0, 1),
                StateFeature::Random,
            ],
            Some(vec![3, 1]),
        );
        let m = AbstractionMap::new(&a, 3, 5).unwrap();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        let out = m.map(&[1.0, 0.25, -0.5], &mut rng).unwrap();
        assert_eq!(&out[..2], &[-0.5, 0.75]);
        assert!((0.0..1.0).contains(&out[2]));
        // Same seed, same draw.
        let mut rng2 = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        assert_eq!(m.map(&[1.0, 0.25, -0.5], &mut rng2).unwrap(), out);
        assert_eq!(m.actions(), &[3, 1]);
        assert_eq!(m.primitive(1), Some(1));
        assert_eq!(m.local(3), Some(0));
        assert_eq!(m.local(2), None);
        assert_eq!(m.basis().unwrap().len(), 27);
        assert!(matches!(
            m.map(&[1.0, f64::NAN, 0.0], &mut rng),
            Err(LearnError::NonFinite { .. })
        ));
        assert!(matches!(
            m.map(&[1.0], &mut rng),
            Err(LearnError::Dimension { .. })
        ));
    }

    #[test]
    fn refuses_bad_abstractions() {
        let err = |a: Abstraction| AbstractionMap::new(&a, 2, 4).unwrap_err().to_string();
        assert!(err(abs(vec![StateFeature::Var(2)], None)).contains("state variable 2"));
        assert!(err(abs(vec![StateFeature::Var(0)], Some(vec![4]))).contains("out of range"));
        assert!(err(abs(vec![StateFeature::Var(0)], Some(vec![1, 1]))).contains("twice"));
        assert!(err(abs(vec![StateFeature::Var(0)], Some(vec![]))).contains("empty"));
        let mut a = abs(vec![StateFeature::Var(0)], None);
        a.bounds.push((0.0, 1.0));
        assert!(err(a).contains("2 bounds for 1 features"));
        let all = AbstractionMap::new(&abs(vec![StateFeature::Var(1)], None), 2, 4).unwrap();
        assert_eq!(all.actions(), &[0, 1, 2, 3]);
    }

    fn gate(feature: StateFeature, var: u32, value: f64) -> StateFeature {
        StateFeature::gated_eq(feature, var, value, -9.0)
    }

    #[test]
    fn gated_features_pass_the_inner_value_only_inside_the_gate() {
        // Diff(0, 1) while s2 == 1 and s3 == 0, -9 elsewhere; a gated Var with an interval.
        let both = gate(gate(StateFeature::Diff(0, 1), 2, 1.0), 3, 0.0);
        let interval = StateFeature::Gated {
            feature: Box::new(StateFeature::Var(0)),
            var: 1,
            low: 0.25,
            high: 0.5,
            otherwise: 0.5,
        };
        let m = AbstractionMap::new(&abs(vec![both, interval], None), 4, 2).unwrap();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
        let mut at = |s: [f64; 4]| m.map(&s, &mut rng).unwrap();
        // Both gates open; the interval includes both of its ends.
        assert_eq!(at([0.75, 0.25, 1.0, 0.0]), [0.5, 0.75]);
        assert_eq!(at([0.75, 0.5, 1.0, 0.0]), [0.25, 0.75]);
        // One gate closed closes the conjunction.
        assert_eq!(at([0.75, 0.25, 0.0, 0.0]), [-9.0, 0.75]);
        assert_eq!(at([0.75, 0.25, 1.0, 1.0]), [-9.0, 0.75]);
        assert_eq!(at([0.75, 0.25, 0.0, 1.0]), [-9.0, 0.75]);
        // Outside the interval on either side.
        assert_eq!(at([0.75, 0.625, 1.0, 0.0]), [0.125, 0.5]);
        assert_eq!(at([0.75, 0.125, 1.0, 0.0]), [0.625, 0.5]);
    }

    #[test]
    fn gated_random_draws_whether_or_not_the_gate_is_open() {
        let m = AbstractionMap::new(
            &abs(
                vec![gate(StateFeature::Random, 0, 1.0), StateFeature::Random],
                None,
            ),
            1,
            1,
        )
        .unwrap();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let closed = m.map(&[0.0], &mut rng).unwrap();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let open = m.map(&[1.0], &mut rng).unwrap();
        assert_eq!(closed[0], -9.0);
        assert!((0.0..1.0).contains(&open[0]));
        // Same number of draws: the ungated feature sees the same value.
        assert_eq!(closed[1], open[1]);
    }

    #[test]
    fn refuses_bad_gates() {
        let err = |f: StateFeature| {
            AbstractionMap::new(&abs(vec![f], None), 2, 1)
                .unwrap_err()
                .to_string()
        };
        assert!(
            err(gate(StateFeature::Var(0), 2, 1.0)).contains("feature 0: uses state variable 2")
        );
        assert!(err(gate(StateFeature::Var(5), 0, 1.0)).contains("state variable 5"));
        let inverted = StateFeature::Gated {
            feature: Box::new(StateFeature::Var(0)),
            var: 1,
            low: 1.0,
            high: 0.0,
            otherwise: 0.0,
        };
        assert!(err(inverted).contains("low <= high"));
        let nan = StateFeature::gated_eq(StateFeature::Var(0), 1, 0.0, f64::NAN);
        assert!(err(nan).contains("non-finite otherwise"));
        let mut deep = StateFeature::Var(0);
        for _ in 0..MAX_GATE_DEPTH {
            deep = gate(deep, 1, 0.0);
        }
        assert!(AbstractionMap::new(&abs(vec![deep.clone()], None), 2, 1).is_ok());
        assert!(err(gate(deep, 1, 0.0)).contains("nested deeper than 8"));
    }
}
