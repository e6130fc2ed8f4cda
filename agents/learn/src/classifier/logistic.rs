//! Weighted logistic regression initiation classifier (seed §3.3.1): full tensor polynomial
//! features of degree 2 (81 for 4 variables), weights initialised to 0 (so the set is true
//! everywhere), learning rate η = 0.1, k = 100 sweeps over the data for each new data point,
//! class weights per [`ClassWeighting`], optional δ_max restriction to the neighbourhood of
//! the positive examples.
//!
//! A sweep is one pass of stochastic gradient ascent on the weighted log-likelihood over every
//! example held (all of them, or with [`InitiationClassifier::bound_training`] a class-balanced
//! sample of the older ones followed by the new batch) in insertion order: p = σ(w·φ_i), w ← w + η c_i (y_i − p) φ_i, with c_i the weight of
//! example i's class from the current class fractions. The set is {s : w·φ(s) ≥ 0}.

use skillbus_wire::msg::ClassifierKind;

use super::data::LabelledSet;
use super::linear::{LinearClassifier, LinearFit};
use super::weighting::ClassWeighting;
use crate::error::{LearnError, check_positive};
use crate::kernels::{axpy, dot};

/// Parameters of the logistic classifier; `Default` is the seed's Table 3.1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LogisticConfig {
    /// Polynomial degree (2).
    pub degree: u32,
    /// η (0.1).
    pub learning_rate: f64,
    /// k, sweeps per new data point (100).
    pub sweeps_per_point: u32,
    /// Class weights ([`ClassWeighting::Seed`], the seed's literal wording).
    pub weighting: ClassWeighting,
    /// δ_max; the seed turns it on (0.1) once the set has converged.
    pub max_distance: Option<f64>,
}

impl Default for LogisticConfig {
    fn default() -> LogisticConfig {
        LogisticConfig {
            degree: 2,
            learning_rate: 0.1,
            sweeps_per_point: 100,
            weighting: ClassWeighting::Seed,
            max_distance: None,
        }
    }
}

/// Numerically stable logistic function.
#[inline]
pub fn sigmoid(z: f64) -> f64 {
    if z >= 0.0 {
        1.0 / (1.0 + (-z).exp())
    } else {
        let e = z.exp();
        e / (1.0 + e)
    }
}

/// The logistic initiation classifier.
pub type LogisticClassifier = LinearClassifier<LogisticConfig>;

/// `n` sweeps of weighted stochastic gradient ascent over the examples `data` holds.
fn sweep(cfg: &LogisticConfig, data: &LabelledSet, w: &mut [f64], n: u32) {
    let (fp, fn_) = data.fractions();
    let (cp, cn) = cfg.weighting.weights(fp, fn_);
    let eta = cfg.learning_rate;
    for _ in 0..n {
        for i in 0..data.len() {
            let (phi, y) = data.example(i);
            let p = sigmoid(dot(w, phi));
            let (target, c) = if y { (1.0, cp) } else { (0.0, cn) };
            axpy(eta * c * (target - p), phi, w);
        }
    }
}

impl LinearClassifier<LogisticConfig> {
    /// Runs `n` sweeps over the data.
    pub fn sweep(&mut self, n: u32) {
        let (cfg, data, w) = self.parts();
        sweep(cfg, data, w, n);
    }
}

impl LinearFit for LogisticConfig {
    const KIND: ClassifierKind = ClassifierKind::Logistic;

    fn degree(&self) -> u32 {
        self.degree
    }

    fn max_distance(&self) -> Option<f64> {
        self.max_distance
    }

    fn set_max_distance(&mut self, d: Option<f64>) {
        self.max_distance = d;
    }

    /// η must be finite and > 0.
    fn check(&self) -> Result<(), LearnError> {
        check_positive("learning_rate", self.learning_rate)
    }

    /// k sweeps over all the data held, after one new point (the seed's rule) or after a
    /// batch (e.g. the states of one option execution): for a batch that is k·(batch − 1)
    /// sweeps fewer than adding its points one by one, the cost that makes the per-point rule
    /// quadratic.
    fn fit(&self, data: &LabelledSet, w: &mut [f64]) -> Result<(), LearnError> {
        sweep(self, data, w, self.sweeps_per_point);
        Ok(())
    }
}
