//! The priors of the segment model (DESIGN §5): the conjugate noise/weight prior of the
//! marginal likelihood, and the geometric segment-length prior with expected length k.

use crate::error::{CstError, check_positive};

/// Prior of the segment model y = Φw + ε: ε ~ N(0, σ²I), w ~ N(0, σ²δ²I),
/// σ² ~ InvGamma(v/2, u/2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NoisePrior {
    delta: f64,
    u: f64,
    v: f64,
    /// δ⁻², added to the diagonal of A.
    inv_delta2: f64,
    ln_delta: f64,
    /// (v/2) ln u − ln|Γ(v/2)|: the part of log P that depends on neither the data nor n.
    constant: f64,
}

impl NoisePrior {
    /// From the seed's footnote 2: expected noise variance σ_v² and scaling β_v (closer to 0 is
    /// flatter), u = σ_v² + β_v, v = β_v/σ_v² − 1.
    ///
    /// With β_v < σ_v² this gives −1 < v < 0 (the seed's own values, e.g. σ_v² = 15²,
    /// β_v = 10⁻⁴, do): an improper prior on σ². The marginal likelihood is then read with
    /// ln|Γ(v/2)|, a constant per segment, and every term that depends on the data stays
    /// well defined because n + v > 0 for n ≥ 1.
    ///
    /// # Errors
    /// σ_v², β_v or δ not finite and positive.
    pub fn from_variance(sigma_v2: f64, beta_v: f64, delta: f64) -> Result<NoisePrior, CstError> {
        check_positive("sigma_v2", sigma_v2)?;
        check_positive("beta_v", beta_v)?;
        NoisePrior::new(sigma_v2 + beta_v, beta_v / sigma_v2 - 1.0, delta)
    }

    /// Directly from u, v and δ.
    ///
    /// # Errors
    /// u or δ not finite and positive, v not finite and > −1, or v = 0.
    pub fn new(u: f64, v: f64, delta: f64) -> Result<NoisePrior, CstError> {
        check_positive("u", u)?;
        check_positive("delta", delta)?;
        if !(v.is_finite() && v > -1.0) {
            return Err(CstError::Parameter {
                name: "v",
                value: v,
                reason: "must be finite and > -1 (so that n + v > 0 for every segment)",
            });
        }
        let constant = 0.5 * v * u.ln() - libm::lgamma(0.5 * v);
        if !constant.is_finite() {
            return Err(CstError::Parameter {
                name: "v",
                value: v,
                reason: "Γ(v/2) has a pole there (v = 0, i.e. β_v = σ_v²)",
            });
        }
        let inv_delta2 = delta.powi(-2);
        if !(inv_delta2.is_finite() && inv_delta2 > 0.0) {
            return Err(CstError::Parameter {
                name: "delta",
                value: delta,
                reason: "δ⁻² must be finite and > 0",
            });
        }
        Ok(NoisePrior {
            delta,
            u,
            v,
            inv_delta2,
            ln_delta: delta.ln(),
            constant,
        })
    }

    pub fn delta(&self) -> f64 {
        self.delta
    }

    pub fn u(&self) -> f64 {
        self.u
    }

    pub fn v(&self) -> f64 {
        self.v
    }

    /// δ⁻², the diagonal of D.
    pub fn inv_delta2(&self) -> f64 {
        self.inv_delta2
    }

    pub fn ln_delta(&self) -> f64 {
        self.ln_delta
    }

    /// (v/2) ln u − ln|Γ(v/2)|.
    pub fn constant(&self) -> f64 {
        self.constant
    }
}

/// The geometric segment-length prior g(l) = p(1−p)^{l−1}, G(l) = 1 − (1−p)^l, p = 1/k.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LengthPrior {
    p: f64,
    ln_p: f64,
    ln_1mp: f64,
}

impl LengthPrior {
    /// Expected segment length `k` > 1 (in steps).
    ///
    /// # Errors
    /// `k` not finite or not > 1.
    pub fn with_expected_length(k: f64) -> Result<LengthPrior, CstError> {
        if !(k.is_finite() && k > 1.0) {
            return Err(CstError::Parameter {
                name: "expected_length",
                value: k,
                reason: "must be finite and > 1",
            });
        }
        let p = 1.0 / k;
        Ok(LengthPrior {
            p,
            ln_p: p.ln(),
            ln_1mp: (-p).ln_1p(),
        })
    }

    pub fn p(&self) -> f64 {
        self.p
    }

    /// ln(1 − G(l − 1)) = (l − 1) ln(1 − p): a segment lasts at least `l` steps.
    pub fn ln_survival(&self, l: usize) -> f64 {
        l.saturating_sub(1) as f64 * self.ln_1mp
    }

    /// ln g(l) − ln(1 − G(l − 1)) = ln p: the segment ends at its `l`-th step.
    pub fn ln_hazard(&self) -> f64 {
        self.ln_p
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn footnote_parameters() {
        let p = NoisePrior::from_variance(225.0, 1e-4, 100.0).unwrap();
        assert!((p.u() - (225.0 + 1e-4)).abs() < 1e-12);
        assert!((p.v() - (1e-4 / 225.0 - 1.0)).abs() < 1e-15);
        assert_eq!(p.inv_delta2(), 1e-4);
        assert!(NoisePrior::from_variance(0.0, 1.0, 1.0).is_err());
        assert!(NoisePrior::new(1.0, -1.0, 1.0).is_err());
        assert!(NoisePrior::new(1.0, 2.0, 0.0).is_err());
        // β_v = σ_v² gives v = 0, the pole of Γ(v/2).
        assert!(NoisePrior::from_variance(0.001, 0.001, 1.0).is_err());
        assert!(NoisePrior::new(1.0, 0.0, 1.0).is_err());
    }

    #[test]
    fn geometric_length_prior() {
        let g = LengthPrior::with_expected_length(4.0).unwrap();
        // g(l)/(1 − G(l−1)) = p for every l.
        for l in 1..10usize {
            let gl = 0.25 * 0.75f64.powi(l as i32 - 1);
            let surv = 1.0 - (1.0 - 0.75f64.powi(l as i32 - 1));
            assert!((g.ln_survival(l) - surv.ln()).abs() < 1e-12);
            assert!((gl.ln() - surv.ln() - g.ln_hazard()).abs() < 1e-12);
        }
        assert!(LengthPrior::with_expected_length(1.0).is_err());
    }
}
