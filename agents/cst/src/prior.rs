//! The priors of the segment model (DESIGN §5): the conjugate noise/weight prior of the
//! marginal likelihood, and the geometric segment-length prior with expected length k.

use skillbus_wire::msg::NoisePriorReading;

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
    /// The default reading of the seed's footnote 2 (expected noise variance σ_v², sharpness
    /// β_v, "closer to zero is flatter"): σ² ~ InvGamma(v/2, u/2) with v = β_v/σ_v² and
    /// u = (v + 2)σ_v², so that σ_v² is the prior's mode u/(v + 2) for every β_v. The footnote's own
    /// u = σ_v² + β_v, v = β_v/σ_v² − 1 has the same mode (u/(v + 2) = σ_v²) but a shape one
    /// smaller, which is negative, an improper prior, whenever β_v < σ_v², as in every
    /// parameter set of the seed; then lnΓ((n + v)/2) rewards a one-step segment by about
    /// ln(2σ_v²/β_v) nats. Dropping the −1 keeps the footnote's prior where it is proper and
    /// sharp (β_v ≫ σ_v²: the two shapes differ by one in β_v/σ_v²) and makes the flat end
    /// proper (v → 0⁺). Derivation: docs/decisions/cst-noise-prior.md.
    ///
    /// # Errors
    /// σ_v², β_v or δ not finite and positive.
    pub fn from_variance(sigma_v2: f64, beta_v: f64, delta: f64) -> Result<NoisePrior, CstError> {
        NoisePrior::read(NoisePriorReading::Mode, sigma_v2, beta_v, delta)
    }

    /// The footnote as printed: u = σ_v² + β_v, v = β_v/σ_v² − 1. With β_v < σ_v² (the seed's
    /// own values) −1 < v < 0: an improper prior on σ², read with ln|Γ(v/2)|; every term
    /// that depends on the data stays defined because n + v > 0 for n ≥ 1. For comparison
    /// only: it segments realistic trajectories into one-step pieces.
    ///
    /// # Errors
    /// σ_v², β_v or δ not finite and positive, or β_v = σ_v² (v = 0, a pole of Γ).
    pub fn literal(sigma_v2: f64, beta_v: f64, delta: f64) -> Result<NoisePrior, CstError> {
        NoisePrior::read(NoisePriorReading::Literal, sigma_v2, beta_v, delta)
    }

    /// σ_v², β_v and δ under `reading`.
    ///
    /// # Errors
    /// As [`NoisePrior::from_variance`] and [`NoisePrior::literal`].
    pub fn read(
        reading: NoisePriorReading,
        sigma_v2: f64,
        beta_v: f64,
        delta: f64,
    ) -> Result<NoisePrior, CstError> {
        check_positive("sigma_v2", sigma_v2)?;
        check_positive("beta_v", beta_v)?;
        match reading {
            NoisePriorReading::Mode => {
                let v = beta_v / sigma_v2;
                check_positive("beta_v / sigma_v2", v)?;
                NoisePrior::new((v + 2.0) * sigma_v2, v, delta)
            }
            NoisePriorReading::Literal => {
                NoisePrior::new(sigma_v2 + beta_v, beta_v / sigma_v2 - 1.0, delta)
            }
        }
    }

    /// The prior's mode u/(v + 2), σ_v² under either reading.
    pub fn mode(&self) -> f64 {
        self.u / (self.v + 2.0)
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
    fn mode_reading_is_proper_with_mode_sigma_v2() {
        for (s2, b) in [(225.0, 1e-4), (3600.0, 1e-6), (1.0, 100.0), (0.09, 0.001)] {
            let p = NoisePrior::from_variance(s2, b, 100.0).unwrap();
            assert!(p.v() > 0.0, "proper: v = {}", p.v());
            assert!((p.v() - b / s2).abs() < 1e-15);
            assert!((p.mode() - s2).abs() < 1e-9 * s2);
            // The footnote's prior has the same mode.
            let l = NoisePrior::literal(s2, b, 100.0).unwrap();
            assert!((l.mode() - s2).abs() < 1e-9 * s2);
        }
        // Sharp priors: the two readings differ by one in the shape only.
        let (p, l) = (
            NoisePrior::from_variance(1.0, 1e4, 1.0).unwrap(),
            NoisePrior::literal(1.0, 1e4, 1.0).unwrap(),
        );
        assert!((p.v() - l.v() - 1.0).abs() < 1e-9);
        assert!(NoisePrior::from_variance(1.0, 0.0, 1.0).is_err());
        assert!(NoisePrior::from_variance(f64::NAN, 1.0, 1.0).is_err());
    }

    #[test]
    fn footnote_parameters() {
        let p = NoisePrior::literal(225.0, 1e-4, 100.0).unwrap();
        assert!((p.u() - (225.0 + 1e-4)).abs() < 1e-12);
        assert!((p.v() - (1e-4 / 225.0 - 1.0)).abs() < 1e-15);
        assert_eq!(p.inv_delta2(), 1e-4);
        assert!(NoisePrior::literal(0.0, 1.0, 1.0).is_err());
        assert!(NoisePrior::new(1.0, -1.0, 1.0).is_err());
        assert!(NoisePrior::new(1.0, 2.0, 0.0).is_err());
        // β_v = σ_v² gives v = 0, the pole of Γ(v/2).
        assert!(NoisePrior::literal(0.001, 0.001, 1.0).is_err());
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
