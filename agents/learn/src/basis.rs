//! The [`Basis`] trait (a feature map φ over an abstract state) and [`Indicator`], a one-hot
//! tabular basis for discrete problems and for testing the learners against exact answers.

use std::fmt::Debug;

/// A vector of basis functions φ(x) over `inputs()` variables (seed eq. 2.2: V = w·φ).
pub trait Basis: Debug {
    /// Number of input variables.
    fn inputs(&self) -> usize;
    /// Number of basis functions.
    fn len(&self) -> usize;
    /// Always false: a basis has at least one function (constructors refuse empty ones).
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Writes φ(x) into `out`. Callers guarantee `x.len() == inputs()`, `out.len() == len()`
    /// and finite `x`. `scratch` is a reusable buffer the basis may grow once (so repeated
    /// calls do not allocate).
    fn eval_into(&self, x: &[f64], out: &mut [f64], scratch: &mut Vec<f64>);
    /// Multiplier of the learning rate for feature `i` (α_i = α · step_scale(i)).
    fn step_scale(&self, i: usize) -> f64;
    /// An upper bound on |φ_i(x)| over all inputs (used to bound eligibility traces).
    fn max_abs_feature(&self) -> f64;
    /// Weights `w` with `w·φ(x) = value` for every `x`, if the basis can represent a constant.
    fn constant_weights(&self, value: f64) -> Option<Vec<f64>>;
}

/// One-hot features of a single discrete input: `x[0]` is rounded to an index in `0..n`
/// (clamped), whose feature is 1 and every other 0. A linear value function over it is a table.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Indicator {
    n: usize,
}

impl Indicator {
    /// `None` for `n == 0`.
    pub fn new(n: usize) -> Option<Indicator> {
        (n > 0).then_some(Indicator { n })
    }

    /// The index `x` selects.
    pub fn index(&self, x: f64) -> usize {
        let r = x.round();
        if r <= 0.0 {
            0
        } else {
            (r as usize).min(self.n - 1)
        }
    }
}

impl Basis for Indicator {
    fn inputs(&self) -> usize {
        1
    }
    fn len(&self) -> usize {
        self.n
    }
    fn eval_into(&self, x: &[f64], out: &mut [f64], _scratch: &mut Vec<f64>) {
        out.fill(0.0);
        out[self.index(x[0])] = 1.0;
    }
    fn step_scale(&self, _i: usize) -> f64 {
        1.0
    }
    fn max_abs_feature(&self) -> f64 {
        1.0
    }
    fn constant_weights(&self, value: f64) -> Option<Vec<f64>> {
        Some(vec![value; self.n])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_hot_rounds_and_clamps() {
        let b = Indicator::new(3).unwrap();
        let mut out = vec![9.0; 3];
        let mut s = Vec::new();
        b.eval_into(&[1.2], &mut out, &mut s);
        assert_eq!(out, vec![0.0, 1.0, 0.0]);
        b.eval_into(&[7.0], &mut out, &mut s);
        assert_eq!(out, vec![0.0, 0.0, 1.0]);
        b.eval_into(&[-4.0], &mut out, &mut s);
        assert_eq!(out, vec![1.0, 0.0, 0.0]);
        assert!(Indicator::new(0).is_none());
        let w = b.constant_weights(2.5).unwrap();
        assert_eq!(crate::kernels::dot(&w, &out), 2.5);
    }
}
