//! Abstractions as maps (seed §4.1): σ computes the abstract features from the full state, τ
//! restricts the actions; built from the wire form [`skillbus_bus::msg::Abstraction`].

use rand::Rng;
use skillbus_bus::msg::{Abstraction, FourierSpec, StateFeature};

use crate::error::{LearnError, check_finite, check_len};
use crate::fourier::FourierBasis;

/// One resolved abstract feature.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Feature {
    Var(usize),
    Diff(usize, usize),
    Random,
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
    /// A feature naming a variable outside the state, a bounds count different from the feature
    /// count, bad bounds, an action out of range, repeated or an empty action subset.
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
        let var = |i: u32| -> Result<usize, LearnError> {
            let i = i as usize;
            if i < state_dim {
                Ok(i)
            } else {
                Err(bad(format!(
                    "feature uses state variable {i}, the state has {state_dim}"
                )))
            }
        };
        let features = abs
            .features
            .iter()
            .map(|f| {
                Ok(match *f {
                    StateFeature::Var(i) => Feature::Var(var(i)?),
                    StateFeature::Diff(a, b) => Feature::Diff(var(a)?, var(b)?),
                    StateFeature::Random => Feature::Random,
                })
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
            *o = match *f {
                Feature::Var(i) => state[i],
                Feature::Diff(a, b) => state[a] - state[b],
                Feature::Random => rng.random::<f64>(),
            };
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

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use skillbus_bus::msg::FourierKind;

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
}
