//! The posterior over abstractions from their BIC values (seed §4.1.1: BIC ≈ ln p(D|M_i), so
//! by Bayes' rule P(M_i|D) ∝ P(M_i) exp(BIC_i)), normalised stably by log-sum-exp.

use crate::error::SelectError;

/// Prior belief over the library's abstractions.
#[derive(Debug, Clone, PartialEq, Default)]
pub enum Prior {
    /// Every abstraction equally likely.
    #[default]
    Uniform,
    /// Non-negative weights, one per abstraction in library order (normalised here; a zero
    /// weight rules an abstraction out).
    Weights(Vec<f64>),
}

impl Prior {
    /// ln P(M_i) for `n` abstractions (−∞ for a zero weight).
    ///
    /// # Errors
    /// A weight count other than `n`, a negative or non-finite weight, or weights summing to 0.
    pub fn log_weights(&self, n: usize) -> Result<Vec<f64>, SelectError> {
        match self {
            Prior::Uniform => Ok(vec![-(n as f64).ln(); n]),
            Prior::Weights(w) => {
                if w.len() != n {
                    return Err(SelectError::Prior(format!(
                        "{} weights for {n} abstractions",
                        w.len()
                    )));
                }
                if let Some((i, x)) = w
                    .iter()
                    .enumerate()
                    .find(|(_, x)| !(x.is_finite() && **x >= 0.0))
                {
                    return Err(SelectError::Prior(format!(
                        "weight {i} is {x}: weights must be finite and >= 0"
                    )));
                }
                let total: f64 = w.iter().sum();
                if !(total > 0.0 && total.is_finite()) {
                    return Err(SelectError::Prior(format!(
                        "weights sum to {total}: need a finite positive total"
                    )));
                }
                let ln_total = total.ln();
                Ok(w.iter().map(|x| x.ln() - ln_total).collect())
            }
        }
    }
}

/// ln Σ exp(x_i), ignoring −∞ terms; −∞ when every term is −∞ (or the slice is empty).
pub fn log_sum_exp(xs: &[f64]) -> f64 {
    let max = xs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if max == f64::NEG_INFINITY {
        return f64::NEG_INFINITY;
    }
    let sum: f64 = xs.iter().map(|&x| (x - max).exp()).sum();
    max + sum.ln()
}

/// ln P(M_i|D) = ln P(M_i) + BIC_i − ln Σ_j P(M_j) exp(BIC_j) for each i; an abstraction with
/// BIC −∞ (not scored) or prior 0 gets −∞.
///
/// # Errors
/// Length mismatch, a NaN or +∞ BIC, or no abstraction with a finite log-joint.
pub fn log_posterior(bic: &[f64], log_prior: &[f64]) -> Result<Vec<f64>, SelectError> {
    if bic.len() != log_prior.len() {
        return Err(SelectError::Dimension {
            what: "BIC values".to_owned(),
            got: bic.len(),
            expected: log_prior.len(),
        });
    }
    if let Some(i) = bic.iter().position(|x| x.is_nan() || *x == f64::INFINITY) {
        return Err(SelectError::NonFinite {
            what: format!("BIC of abstraction {i}"),
            value: bic[i],
        });
    }
    let joint: Vec<f64> = bic.iter().zip(log_prior).map(|(b, p)| b + p).collect();
    let max = joint.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if max == f64::NEG_INFINITY {
        return Err(SelectError::EmptyData(
            "no abstraction could be scored with a non-zero prior",
        ));
    }
    // (x_i − max) − ln Σ exp(x_j − max): the differences are exact for nearby values, so a
    // posterior keeps full precision even when the BIC values are ~10⁶ (ulp ~10⁻¹⁰).
    let ln_sum = joint.iter().map(|&x| (x - max).exp()).sum::<f64>().ln();
    Ok(joint.iter().map(|&x| (x - max) - ln_sum).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn posterior_of_huge_bic_values_is_finite_and_normalised() {
        // exp(-1e6) underflows; the log-sum-exp does not.
        let lp = log_posterior(&[-1e6, -1e6 + 0.5, f64::NEG_INFINITY], &[0.0; 3]).unwrap();
        let p: Vec<f64> = lp.iter().map(|x| x.exp()).collect();
        let p0 = 1.0 / (1.0 + 0.5f64.exp());
        assert!((p[0] - p0).abs() < 1e-12 && (p[1] - (1.0 - p0)).abs() < 1e-12);
        assert_eq!(p[2], 0.0);
        assert!(log_posterior(&[f64::NAN], &[0.0]).is_err());
        assert!(log_posterior(&[f64::NEG_INFINITY], &[0.0]).is_err());
    }

    #[test]
    fn priors_are_validated_and_normalised() {
        let u = Prior::Uniform.log_weights(4).unwrap();
        assert!((u[0] - 0.25f64.ln()).abs() < 1e-15);
        let w = Prior::Weights(vec![1.0, 3.0, 0.0]).log_weights(3).unwrap();
        assert!((w[1] - 0.75f64.ln()).abs() < 1e-15 && w[2] == f64::NEG_INFINITY);
        for bad in [
            vec![1.0],
            vec![-1.0, 1.0],
            vec![0.0, 0.0],
            vec![f64::NAN, 1.0],
        ] {
            assert!(matches!(
                Prior::Weights(bad).log_weights(2),
                Err(SelectError::Prior(_))
            ));
        }
        assert_eq!(log_sum_exp(&[]), f64::NEG_INFINITY);
    }
}
