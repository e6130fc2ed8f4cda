//! The basis a segment model regresses on: a Fourier basis (the seed's choice for value
//! functions, §5.2.1) or a tensor polynomial over inputs scaled to `[0, 1]` (the linear and
//! quadratic models of seed Fig. 5.1).

use skillbus_learn::poly::PolyFeatures;
use skillbus_learn::scale::unit;
use skillbus_learn::{Basis, FourierBasis};
use skillbus_wire::msg::FourierSpec;

use crate::error::CstError;

/// A feature map φ over a model's inputs.
#[derive(Debug, Clone, PartialEq)]
pub enum SegmentBasis {
    Fourier(FourierBasis),
    /// Every product `Π u_i^{a_i}`, `a_i ∈ 0..=degree`, of the inputs `u_i` scaled to `[0, 1]`
    /// (clamped) from `bounds`.
    Polynomial {
        poly: PolyFeatures,
        bounds: Vec<(f64, f64)>,
    },
}

impl SegmentBasis {
    /// A Fourier basis of `spec` over inputs with `bounds`.
    ///
    /// # Errors
    /// As [`FourierBasis::new`].
    pub fn fourier(spec: FourierSpec, bounds: Vec<(f64, f64)>) -> Result<SegmentBasis, CstError> {
        Ok(SegmentBasis::Fourier(FourierBasis::new(spec, bounds)?))
    }

    /// A polynomial basis of `degree` over inputs with `bounds` (degree 1 over one input is
    /// `[1, u]`, degree 2 is `[1, u, u²]`).
    ///
    /// # Errors
    /// No inputs, non-finite or inverted bounds, or too many features.
    pub fn polynomial(degree: u32, bounds: Vec<(f64, f64)>) -> Result<SegmentBasis, CstError> {
        let bad = |reason: String| CstError::Model {
            model: format!("polynomial of degree {degree}"),
            reason,
        };
        if bounds.is_empty() {
            return Err(bad("no inputs".to_owned()));
        }
        for (i, &(low, high)) in bounds.iter().enumerate() {
            if !(low.is_finite() && high.is_finite() && low < high) {
                return Err(bad(format!(
                    "bounds of input {i} must be finite with low < high, got ({low}, {high})"
                )));
            }
        }
        let poly = PolyFeatures::new(degree, bounds.len())
            .filter(|p| p.len() <= skillbus_learn::fourier::MAX_FEATURES)
            .ok_or_else(|| bad(format!("too many features over {} inputs", bounds.len())))?;
        Ok(SegmentBasis::Polynomial { poly, bounds })
    }

    /// Number of basis functions m.
    pub fn len(&self) -> usize {
        match self {
            SegmentBasis::Fourier(f) => f.len(),
            SegmentBasis::Polynomial { poly, .. } => poly.len(),
        }
    }

    /// Always false: constructors refuse empty bases.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Number of inputs.
    pub fn inputs(&self) -> usize {
        match self {
            SegmentBasis::Fourier(f) => f.inputs(),
            SegmentBasis::Polynomial { bounds, .. } => bounds.len(),
        }
    }

    /// φ(x) into `out`. The caller guarantees `x.len() == inputs()`, `out.len() == len()` and
    /// finite `x`; `scratch` is reused between calls.
    pub fn eval_into(&self, x: &[f64], out: &mut [f64], scratch: &mut Vec<f64>) {
        match self {
            SegmentBasis::Fourier(f) => Basis::eval_into(f, x, out, scratch),
            SegmentBasis::Polynomial { poly, bounds } => {
                scratch.clear();
                scratch.extend(x.iter().zip(bounds).map(|(&xi, &b)| unit(xi, b)));
                poly.eval_into(scratch, out);
            }
        }
    }

    /// φ(x) as a new vector.
    pub fn eval(&self, x: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; self.len()];
        self.eval_into(x, &mut out, &mut Vec::new());
        out
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use skillbus_wire::msg::FourierKind;

    #[test]
    fn polynomial_scales_then_expands() {
        let b = SegmentBasis::polynomial(2, vec![(0.0, 4.0)]).unwrap();
        assert_eq!(b.len(), 3);
        assert_eq!(b.eval(&[2.0]), vec![1.0, 0.5, 0.25]);
        assert_eq!(b.eval(&[8.0]), vec![1.0, 1.0, 1.0]);
        assert!(SegmentBasis::polynomial(1, vec![]).is_err());
        assert!(SegmentBasis::polynomial(1, vec![(1.0, 1.0)]).is_err());
    }

    #[test]
    fn fourier_is_the_learning_core_basis() {
        let spec = FourierSpec {
            order: 1,
            kind: FourierKind::Full,
        };
        let b = SegmentBasis::fourier(spec, vec![(0.0, 1.0); 2]).unwrap();
        assert_eq!(b.len(), 4);
        let phi = b.eval(&[0.5, 0.0]);
        // c = (0,0), (0,1), (1,0), (1,1): cos 0, cos 0, cos π/2, cos π/2.
        for (got, want) in phi.iter().zip([1.0, 1.0, 0.0, 0.0]) {
            assert!((got - want).abs() < 1e-12);
        }
    }
}
