//! Ridge regression with the regularisation λ chosen by k-fold cross-validation (seed §5.4.1:
//! a segment's policy fitted from features to continuous actions, λ by 10-fold
//! cross-validation on the same trajectories).
//!
//! W = (ΦᵀΦ + λI)⁻¹ΦᵀY for every output column. Folds are contiguous blocks of the samples, in
//! the order given: demonstration samples are correlated in time, and an interleaved split would
//! put each held-out sample between two training neighbours and favour λ → 0. Every fold's
//! statistics are subtracted from the totals, so the cross-validation costs one pass over the
//! data plus a Cholesky solve per fold and λ.

use nalgebra::{DMatrix, DVector};
use skillbus_learn::lstd::{LstdError, solve_regularised_spd};

/// How λ is chosen.
#[derive(Debug, Clone, PartialEq)]
pub struct RidgeConfig {
    /// Number of cross-validation folds (seed: 10); fewer samples than folds means one fold
    /// per sample (leave-one-out).
    pub folds: usize,
    /// The candidate λ values, each > 0.
    pub lambdas: Vec<f64>,
}

impl Default for RidgeConfig {
    /// 10 folds; λ = 10^-6, 10^-5.5, …, 10^3.
    fn default() -> Self {
        RidgeConfig {
            folds: 10,
            lambdas: (0..=18)
                .map(|i| 10f64.powf(-6.0 + 0.5 * i as f64))
                .collect(),
        }
    }
}

/// Why a fit was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RidgeError {
    #[error("ridge regression needs at least 2 samples, got {0}")]
    TooFewSamples(usize),
    #[error("sample {index}: {what} has {got} entries, expected {expected}")]
    Dimension {
        index: usize,
        what: &'static str,
        got: usize,
        expected: usize,
    },
    #[error("sample {index}: {what} is not finite")]
    NonFinite { index: usize, what: &'static str },
    #[error("invalid ridge configuration: {0}")]
    Config(String),
    #[error(transparent)]
    Solve(#[from] LstdError),
}

/// The chosen λ, the weights fitted with it on all samples, and the cross-validation curve.
#[derive(Debug, Clone, PartialEq)]
pub struct RidgeFit {
    pub lambda: f64,
    /// One weight vector (over the features) per output.
    pub weights: Vec<Vec<f64>>,
    /// (λ, mean squared held-out error over all outputs) for every candidate, in order.
    pub cv_error: Vec<(f64, f64)>,
}

impl RidgeFit {
    /// The fitted outputs at `features`.
    pub fn predict(&self, features: &[f64]) -> Vec<f64> {
        self.weights
            .iter()
            .map(|w| w.iter().zip(features).map(|(a, b)| a * b).sum())
            .collect()
    }
}

/// Σ φφᵀ and Σ φyᵀ of a set of samples.
struct Moments {
    a: DMatrix<f64>,
    b: DMatrix<f64>,
}

impl Moments {
    fn of(features: &[Vec<f64>], targets: &[Vec<f64>], m: usize, d: usize) -> Moments {
        let mut a = DMatrix::zeros(m, m);
        let mut b = DMatrix::zeros(m, d);
        for (phi, y) in features.iter().zip(targets) {
            let phi = DVector::from_column_slice(phi);
            a.syger(1.0, &phi, &phi, 1.0);
            for (k, yk) in y.iter().enumerate() {
                b.column_mut(k).axpy(*yk, &phi, 1.0);
            }
        }
        Moments { a, b }
    }
}

/// Fits targets (one vector per sample) from features (one vector per sample), choosing λ by
/// contiguous k-fold cross-validation.
///
/// # Errors
/// Fewer than 2 samples, ragged or non-finite data, a bad configuration, or a singular system
/// (only possible for λ = 0, which the configuration refuses).
pub fn fit_ridge(
    features: &[Vec<f64>],
    targets: &[Vec<f64>],
    config: &RidgeConfig,
) -> Result<RidgeFit, RidgeError> {
    let (m, d) = check(features, targets, config)?;
    let n = features.len();
    let folds = config.folds.min(n);
    let bounds: Vec<usize> = (0..=folds).map(|f| f * n / folds).collect();
    let total = Moments::of(features, targets, m, d);
    let parts: Vec<Moments> = bounds
        .windows(2)
        .map(|w| Moments::of(&features[w[0]..w[1]], &targets[w[0]..w[1]], m, d))
        .collect();
    let mut cv_error = Vec::with_capacity(config.lambdas.len());
    for &lambda in &config.lambdas {
        let mut sse = 0.0;
        for (f, part) in parts.iter().enumerate() {
            let a = &total.a - &part.a;
            let b = &total.b - &part.b;
            let w = solve_columns(&a, &b, lambda)?;
            for i in bounds[f]..bounds[f + 1] {
                for (k, wk) in w.iter().enumerate() {
                    let pred: f64 = wk.iter().zip(&features[i]).map(|(a, b)| a * b).sum();
                    sse += (pred - targets[i][k]).powi(2);
                }
            }
        }
        cv_error.push((lambda, sse / (n * d) as f64));
    }
    let lambda = cv_error
        .iter()
        .min_by(|x, y| x.1.total_cmp(&y.1))
        .map_or(config.lambdas[0], |x| x.0);
    let weights = solve_columns(&total.a, &total.b, lambda)?;
    Ok(RidgeFit {
        lambda,
        weights,
        cv_error,
    })
}

fn solve_columns(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    lambda: f64,
) -> Result<Vec<Vec<f64>>, RidgeError> {
    b.column_iter()
        .map(|col| Ok(solve_regularised_spd(a, &col.into_owned(), lambda)?))
        .collect()
}

fn check(
    features: &[Vec<f64>],
    targets: &[Vec<f64>],
    config: &RidgeConfig,
) -> Result<(usize, usize), RidgeError> {
    if features.len() < 2 || targets.len() != features.len() {
        return Err(if targets.len() != features.len() {
            RidgeError::Dimension {
                index: 0,
                what: "the target list",
                got: targets.len(),
                expected: features.len(),
            }
        } else {
            RidgeError::TooFewSamples(features.len())
        });
    }
    if config.folds < 2 {
        return Err(RidgeError::Config(format!(
            "folds = {}, need at least 2",
            config.folds
        )));
    }
    if config.lambdas.is_empty() || config.lambdas.iter().any(|l| !(l.is_finite() && *l > 0.0)) {
        return Err(RidgeError::Config(format!(
            "every λ must be finite and > 0, got {:?}",
            config.lambdas
        )));
    }
    let (m, d) = (features[0].len(), targets[0].len());
    for (index, (phi, y)) in features.iter().zip(targets).enumerate() {
        for (what, v, expected) in [("features", phi, m), ("target", y, d)] {
            if v.len() != expected {
                return Err(RidgeError::Dimension {
                    index,
                    what,
                    got: v.len(),
                    expected,
                });
            }
            if v.iter().any(|x| !x.is_finite()) {
                return Err(RidgeError::NonFinite { index, what });
            }
        }
    }
    Ok((m, d))
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn data(n: usize, noise: f64, seed: u64) -> (Vec<Vec<f64>>, Vec<Vec<f64>>) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut xs = Vec::new();
        let mut ys = Vec::new();
        for _ in 0..n {
            let (a, b) = (rng.random::<f64>(), rng.random::<f64>());
            xs.push(vec![1.0, a, b]);
            let e = noise * (rng.random::<f64>() - 0.5);
            ys.push(vec![0.5 + 2.0 * a - b + e, -a + e]);
        }
        (xs, ys)
    }

    #[test]
    fn recovers_a_linear_map_and_prefers_little_regularisation_without_noise() {
        let (x, y) = data(200, 0.0, 1);
        let fit = fit_ridge(&x, &y, &RidgeConfig::default()).unwrap();
        assert_eq!(fit.lambda, 1e-6);
        for (w, want) in fit.weights.iter().zip([[0.5, 2.0, -1.0], [0.0, -1.0, 0.0]]) {
            for (a, b) in w.iter().zip(want) {
                assert!((a - b).abs() < 1e-4, "{w:?}");
            }
        }
        let p = fit.predict(&[1.0, 0.25, 0.5]);
        assert!((p[0] - 0.5).abs() < 1e-4 && (p[1] + 0.25).abs() < 1e-4);
    }

    #[test]
    fn held_out_error_is_the_error_of_fits_without_the_fold() {
        let (x, y) = data(20, 0.3, 2);
        let config = RidgeConfig {
            folds: 4,
            lambdas: vec![0.1],
        };
        let fit = fit_ridge(&x, &y, &config).unwrap();
        let mut sse = 0.0;
        for f in 0..4 {
            let held = f * 5..(f + 1) * 5;
            let keep = |i: &usize| !held.contains(i);
            let xt: Vec<_> = (0..20).filter(keep).map(|i| x[i].clone()).collect();
            let yt: Vec<_> = (0..20).filter(keep).map(|i| y[i].clone()).collect();
            let m = Moments::of(&xt, &yt, 3, 2);
            let w = solve_columns(&m.a, &m.b, 0.1).unwrap();
            for i in held {
                for k in 0..2 {
                    let p: f64 = w[k].iter().zip(&x[i]).map(|(a, b)| a * b).sum();
                    sse += (p - y[i][k]).powi(2);
                }
            }
        }
        assert!((fit.cv_error[0].1 - sse / 40.0).abs() < 1e-12);
    }

    #[test]
    fn many_features_few_noisy_samples_choose_more_regularisation() {
        // 40 irrelevant random features + the 3 true ones, 30 noisy samples: λ → 0 overfits.
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let (x, y) = data(30, 1.0, 4);
        let x: Vec<Vec<f64>> = x
            .into_iter()
            .map(|mut v| {
                v.extend((0..40).map(|_| rng.random::<f64>()));
                v
            })
            .collect();
        let fit = fit_ridge(&x, &y, &RidgeConfig::default()).unwrap();
        assert!(fit.lambda > 1e-3, "λ = {}", fit.lambda);
        let worst = fit.cv_error.iter().map(|e| e.1).fold(0.0, f64::max);
        let best = fit
            .cv_error
            .iter()
            .map(|e| e.1)
            .fold(f64::INFINITY, f64::min);
        assert!(best < worst);
    }

    #[test]
    fn bad_input_is_refused_with_its_place() {
        let (x, mut y) = data(10, 0.1, 5);
        y[3] = vec![f64::NAN, 0.0];
        assert_eq!(
            fit_ridge(&x, &y, &RidgeConfig::default()),
            Err(RidgeError::NonFinite {
                index: 3,
                what: "target"
            })
        );
        let (mut x, y) = data(10, 0.1, 5);
        x[7].pop();
        assert!(matches!(
            fit_ridge(&x, &y, &RidgeConfig::default()),
            Err(RidgeError::Dimension { index: 7, .. })
        ));
        assert_eq!(
            fit_ridge(&x[..1], &y[..1], &RidgeConfig::default()),
            Err(RidgeError::TooFewSamples(1))
        );
        let zero = RidgeConfig {
            folds: 10,
            lambdas: vec![0.0],
        };
        assert!(matches!(
            fit_ridge(&x, &y, &zero),
            Err(RidgeError::Config(_))
        ));
    }

    #[test]
    fn fewer_samples_than_folds_is_leave_one_out() {
        let (x, y) = data(5, 0.2, 6);
        let fit = fit_ridge(&x, &y, &RidgeConfig::default()).unwrap();
        assert_eq!(fit.cv_error.len(), 19);
        assert!(fit.cv_error.iter().all(|e| e.1.is_finite()));
    }
}
