//! The Fourier basis (seed §2.1.1, eq. 2.3; Konidaris & Osentoski 2008): φ_c(x) = cos(π c·x)
//! over inputs scaled to `[0, 1]` from declared bounds (values outside are clamped).
//!
//! * **Full** basis of order n over m variables: every c ∈ {0..n}^m, (n+1)^m functions
//!   (4th order over 4 variables = 625), enumerated lexicographically with the last variable
//!   varying fastest: index `i = Σ_j c_j (n+1)^(m-1-j)`, so `i = 0` is c = 0, the constant.
//! * **Independent** basis (seed §4.2.2): one variable at a time, m·(n+1) functions (10th order
//!   over 120 variables = 1320). Block j (variables in order) holds c = k·e_j for k = 0..n, so
//!   index `i = j (n+1) + k`. The m entries with k = 0 are all the constant 1; they are kept so
//!   the count is m·(n+1) as in the seed.
//!
//! Per-feature learning rates α_i = α/‖c_i‖₂, and α for c = 0 (Konidaris, Osentoski & Thomas
//! 2011; the seed's §2.1.1 refers there for details).
//!
//! [`FourierBasis::eval_into`] does not call `cos` per feature: it takes one `sin_cos` per
//! variable, builds cos(kπx_j), sin(kπx_j) for k = 0..n by angle addition, and combines the
//! variables in the enumeration order with cos(a+b) = cos a cos b − sin a sin b (carrying the
//! sine alongside). [`FourierBasis::eval_direct_into`] is eq. 2.3 verbatim; a test and a proptest
//! show the two agree to 1e-12, and `benches/sarsa.rs` times both.

mod direct;
mod fast;

use skillbus_wire::msg::{FourierKind, FourierSpec};

use crate::basis::Basis;
use crate::error::LearnError;
use crate::scale::unit;

/// Largest basis accepted: 2^24 functions (128 MiB of weights per action).
pub const MAX_FEATURES: usize = 1 << 24;

/// A Fourier basis over inputs with declared bounds.
#[derive(Debug, Clone, PartialEq)]
pub struct FourierBasis {
    spec: FourierSpec,
    bounds: Vec<(f64, f64)>,
    len: usize,
    /// ‖c_i‖₂ per feature.
    norms: Vec<f64>,
}

impl FourierBasis {
    /// A basis of `spec` over inputs scaled by `bounds` (one `(low, high)` per input).
    ///
    /// # Errors
    /// Non-finite bounds or `low > high`, an empty basis (independent over 0 inputs), or more
    /// than [`MAX_FEATURES`] functions.
    pub fn new(spec: FourierSpec, bounds: Vec<(f64, f64)>) -> Result<FourierBasis, LearnError> {
        for (index, &(low, high)) in bounds.iter().enumerate() {
            if !(low.is_finite() && high.is_finite() && low <= high) {
                return Err(LearnError::Bounds { index, low, high });
            }
        }
        let inputs = bounds.len();
        let len = spec
            .num_features(inputs)
            .filter(|&n| n <= MAX_FEATURES)
            .ok_or(LearnError::BasisTooLarge {
                order: spec.order,
                kind: spec.kind,
                inputs,
                limit: MAX_FEATURES,
            })?;
        if len == 0 {
            return Err(LearnError::EmptyBasis {
                order: spec.order,
                kind: spec.kind,
                inputs,
            });
        }
        let mut basis = FourierBasis {
            spec,
            bounds,
            len,
            norms: Vec::new(),
        };
        let mut c = vec![0u32; inputs];
        basis.norms = (0..len)
            .map(|i| {
                basis.coefficients_into(i, &mut c);
                c.iter()
                    .map(|&k| f64::from(k) * f64::from(k))
                    .sum::<f64>()
                    .sqrt()
            })
            .collect();
        Ok(basis)
    }

    pub fn spec(&self) -> FourierSpec {
        self.spec
    }

    pub fn bounds(&self) -> &[(f64, f64)] {
        &self.bounds
    }

    pub fn order(&self) -> u32 {
        self.spec.order
    }

    /// Number of basis functions.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Always false: constructors refuse empty bases.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Number of input variables.
    pub fn inputs(&self) -> usize {
        self.bounds.len()
    }

    /// Writes the coefficient vector c_i of feature `i` into `c` (`c.len() == inputs`).
    pub fn coefficients_into(&self, i: usize, c: &mut [u32]) {
        let per = self.spec.order as usize + 1;
        c.fill(0);
        match self.spec.kind {
            FourierKind::Full => {
                let mut rest = i;
                for cj in c.iter_mut().rev() {
                    *cj = (rest % per) as u32;
                    rest /= per;
                }
            }
            FourierKind::Independent => {
                if let Some(cj) = c.get_mut(i / per) {
                    *cj = (i % per) as u32;
                }
            }
        }
    }

    /// The coefficient vector c_i of feature `i`.
    pub fn coefficients(&self, i: usize) -> Vec<u32> {
        let mut c = vec![0; self.bounds.len()];
        self.coefficients_into(i, &mut c);
        c
    }

    /// ‖c_i‖₂.
    pub fn coefficient_norm(&self, i: usize) -> f64 {
        self.norms[i]
    }

    /// α_i = α/‖c_i‖₂, and α for c_i = 0.
    pub fn step_size(&self, alpha: f64, i: usize) -> f64 {
        alpha * self.step_scale(i)
    }

    /// Every α_i, in feature order.
    pub fn step_sizes(&self, alpha: f64) -> Vec<f64> {
        (0..self.len).map(|i| self.step_size(alpha, i)).collect()
    }

    /// The inputs scaled to `[0, 1]` (clamped) from the declared bounds.
    pub fn scale_into(&self, x: &[f64], out: &mut [f64]) {
        for ((o, &xi), &b) in out.iter_mut().zip(x).zip(&self.bounds) {
            *o = unit(xi, b);
        }
    }

    /// φ(x), fast evaluation (see the module docs). `x.len() == inputs`, `out.len() == len`.
    pub fn eval_into(&self, x: &[f64], out: &mut [f64], scratch: &mut Vec<f64>) {
        match self.spec.kind {
            FourierKind::Full => fast::full(self, x, out, scratch),
            FourierKind::Independent => fast::independent(self, x, out, scratch),
        }
    }

    /// φ(x) by eq. 2.3 directly, one `cos` per feature (the reference for the fast path).
    pub fn eval_direct_into(&self, x: &[f64], out: &mut [f64]) {
        direct::eval(self, x, out);
    }

    /// φ(x) as a new vector (fast evaluation).
    pub fn eval(&self, x: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; self.len];
        self.eval_into(x, &mut out, &mut Vec::new());
        out
    }

    /// φ(x) as a new vector (direct evaluation).
    pub fn eval_direct(&self, x: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; self.len];
        self.eval_direct_into(x, &mut out);
        out
    }
}

impl Basis for FourierBasis {
    fn inputs(&self) -> usize {
        self.bounds.len()
    }
    fn len(&self) -> usize {
        self.len
    }
    fn eval_into(&self, x: &[f64], out: &mut [f64], scratch: &mut Vec<f64>) {
        FourierBasis::eval_into(self, x, out, scratch);
    }
    fn step_scale(&self, i: usize) -> f64 {
        let n = self.norms[i];
        if n > 0.0 { 1.0 / n } else { 1.0 }
    }
    fn max_abs_feature(&self) -> f64 {
        // cos is within [-1, 1]; the angle-addition path can exceed it by a few ulps.
        1.0 + 1e-12
    }
    fn constant_weights(&self, value: f64) -> Option<Vec<f64>> {
        // Feature 0 is c = 0 (φ = 1) in both kinds.
        let mut w = vec![0.0; self.len];
        w[0] = value;
        Some(w)
    }
}

#[cfg(test)]
mod tests;
