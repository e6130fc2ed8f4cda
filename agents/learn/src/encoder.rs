//! A state encoder: the full state, optionally through an abstraction's σ, into a basis's
//! feature vector, with its buffers kept so encoding never allocates after the first call.

use rand::Rng;

use crate::abstraction::AbstractionMap;
use crate::basis::Basis;
use crate::error::{LearnError, check_finite, check_len};
use crate::fourier::FourierBasis;

/// Full state → φ. Without an abstraction the state is the basis's input.
#[derive(Debug, Clone)]
pub struct StateEncoder<B> {
    map: Option<AbstractionMap>,
    basis: B,
    abstract_buf: Vec<f64>,
    scratch: Vec<f64>,
}

impl<B: Basis> StateEncoder<B> {
    /// The state is fed to `basis` as is (it must have `basis.inputs()` variables).
    pub fn new(basis: B) -> StateEncoder<B> {
        StateEncoder {
            map: None,
            basis,
            abstract_buf: Vec::new(),
            scratch: Vec::new(),
        }
    }

    pub fn basis(&self) -> &B {
        &self.basis
    }

    pub fn abstraction(&self) -> Option<&AbstractionMap> {
        self.map.as_ref()
    }

    /// Number of features.
    pub fn len(&self) -> usize {
        self.basis.len()
    }

    /// Always false (a basis is never empty).
    pub fn is_empty(&self) -> bool {
        self.basis.is_empty()
    }

    /// Dimension of the state this encoder reads.
    pub fn state_dim(&self) -> usize {
        self.map
            .as_ref()
            .map_or(self.basis.inputs(), AbstractionMap::state_dim)
    }

    /// φ(σ(state)) into `out` (`out.len() == len()`).
    ///
    /// # Errors
    /// A state of the wrong dimension or with a non-finite value.
    pub fn encode_into<R: Rng + ?Sized>(
        &mut self,
        state: &[f64],
        out: &mut [f64],
        rng: &mut R,
    ) -> Result<(), LearnError> {
        check_len("feature buffer", out.len(), self.basis.len())?;
        match &self.map {
            None => {
                check_len("state", state.len(), self.basis.inputs())?;
                check_finite("state", state)?;
                self.basis.eval_into(state, out, &mut self.scratch);
            }
            Some(map) => {
                self.abstract_buf.resize(map.inputs(), 0.0);
                map.map_into(state, &mut self.abstract_buf, rng)?;
                self.basis
                    .eval_into(&self.abstract_buf, out, &mut self.scratch);
            }
        }
        Ok(())
    }
}

impl StateEncoder<FourierBasis> {
    /// σ of `map` followed by its Fourier basis.
    ///
    /// # Errors
    /// As [`FourierBasis::new`] for the abstraction's basis.
    pub fn with_abstraction(map: AbstractionMap) -> Result<StateEncoder<FourierBasis>, LearnError> {
        let basis = map.basis()?;
        Ok(StateEncoder {
            abstract_buf: vec![0.0; map.inputs()],
            map: Some(map),
            basis,
            scratch: Vec::new(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use skillbus_wire::msg::{Abstraction, FourierKind, FourierSpec, StateFeature};

    #[test]
    fn encodes_through_the_abstraction() {
        let abs = Abstraction {
            name: "dx".into(),
            features: vec![StateFeature::Diff(1, 0)],
            bounds: vec![(0.0, 1.0)],
            actions: None,
            fourier: FourierSpec {
                order: 2,
                kind: FourierKind::Full,
            },
        };
        let map = AbstractionMap::new(&abs, 2, 3).unwrap();
        let mut enc = StateEncoder::with_abstraction(map).unwrap();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
        let mut out = vec![0.0; 3];
        enc.encode_into(&[0.25, 0.75], &mut out, &mut rng).unwrap();
        // u = 0.5: [1, cos π/2, cos π]
        assert!(
            (out[0] - 1.0).abs() < 1e-15 && out[1].abs() < 1e-15 && (out[2] + 1.0).abs() < 1e-15
        );
        assert_eq!(enc.state_dim(), 2);
        let mut short = vec![0.0; 2];
        assert!(enc.encode_into(&[0.0, 0.0], &mut short, &mut rng).is_err());
    }
}
