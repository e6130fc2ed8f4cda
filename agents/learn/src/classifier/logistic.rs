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

use skillbus_bus::msg::{Classifier, ClassifierKind};

use super::data::LabelledSet;
use super::learner::InitiationClassifier;
use super::linear::LinearSet;
use super::weighting::ClassWeighting;
use crate::error::LearnError;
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
#[derive(Debug, Clone)]
pub struct LogisticClassifier {
    cfg: LogisticConfig,
    set: LinearSet,
}

impl LogisticClassifier {
    /// An untrained classifier over states with these bounds.
    ///
    /// # Errors
    /// Bad bounds, too many features, or η not finite and > 0.
    pub fn new(
        bounds: Vec<(f64, f64)>,
        cfg: LogisticConfig,
    ) -> Result<LogisticClassifier, LearnError> {
        if !(cfg.learning_rate.is_finite() && cfg.learning_rate > 0.0) {
            return Err(LearnError::Parameter {
                name: "learning_rate",
                value: cfg.learning_rate,
                reason: "must be finite and > 0",
            });
        }
        let data = LabelledSet::new(bounds, cfg.degree)?;
        Ok(LogisticClassifier {
            cfg,
            set: LinearSet::new(data),
        })
    }

    pub fn config(&self) -> &LogisticConfig {
        &self.cfg
    }

    pub fn data(&self) -> &LabelledSet {
        &self.set.data
    }

    /// Runs `n` sweeps over the data.
    pub fn sweep(&mut self, n: u32) {
        let (fp, fn_) = self.set.data.fractions();
        let (cp, cn) = self.cfg.weighting.weights(fp, fn_);
        let eta = self.cfg.learning_rate;
        for _ in 0..n {
            for i in 0..self.set.data.len() {
                let (phi, y) = self.set.data.example(i);
                let p = sigmoid(dot(&self.set.w, phi));
                let (target, c) = if y { (1.0, cp) } else { (0.0, cn) };
                axpy(eta * c * (target - p), phi, &mut self.set.w);
            }
        }
    }
}

impl InitiationClassifier for LogisticClassifier {
    /// Adds the point, then k sweeps over all the data (the seed's rule).
    fn add_example(&mut self, state: &[f64], positive: bool) -> Result<(), LearnError> {
        self.set.data.push(state, positive)?;
        self.sweep(self.cfg.sweeps_per_point);
        self.set.data.settle();
        Ok(())
    }

    /// Adds every point, then k sweeps over all the data once: for a batch (e.g. the states of
    /// one option execution) this is k·(batch − 1) sweeps fewer than adding them one by one,
    /// the cost that makes the per-point rule quadratic.
    fn add_examples(&mut self, examples: &[(Vec<f64>, bool)]) -> Result<(), LearnError> {
        let mut result = Ok(());
        for (s, y) in examples {
            if let Err(e) = self.set.data.push(s, *y) {
                result = Err(e);
                break;
            }
        }
        self.sweep(self.cfg.sweeps_per_point);
        self.set.data.settle();
        result
    }

    fn predict(&mut self, state: &[f64]) -> Result<bool, LearnError> {
        self.set.predict(state, self.cfg.max_distance)
    }

    fn score(&mut self, state: &[f64]) -> Result<f64, LearnError> {
        self.set.score(state)
    }

    fn examples(&self) -> usize {
        self.set.data.seen()
    }

    fn weights(&self) -> &[f64] {
        self.set.weights()
    }

    fn to_msg(&self) -> Classifier {
        self.set.to_msg(
            ClassifierKind::Logistic,
            self.cfg.degree,
            self.cfg.max_distance,
        )
    }

    fn bound_training(&mut self, per_class: Option<usize>) {
        self.set.data.bound(per_class);
    }

    fn near_negative(&mut self, state: &[f64], d: f64) -> bool {
        self.set.data.near_negative(state, d)
    }

    fn near_positive(&mut self, state: &[f64], d: f64) -> bool {
        self.set.data.near_positive(state, d)
    }

    fn forget_positives_near(&mut self, state: &[f64], d: f64) -> usize {
        self.set.data.forget_positives_within(state, d)
    }

    fn set_max_distance(&mut self, d: Option<f64>) {
        self.cfg.max_distance = d;
    }

    fn mark(&mut self) {
        self.set.mark();
    }

    fn weight_change(&self) -> f64 {
        self.set.weight_change()
    }
}
