//! What the learned initiation classifiers share: the labelled data, the weights over its
//! polynomial features, the δ_max restriction and the convergence reference
//! ([`LinearClassifier`]). Only the fit — logistic sweeps or the SVM's QP — differs between
//! them, and each classifier's config supplies it ([`LinearFit`]).

use std::fmt::Debug;

use skillbus_wire::msg::{Classifier, ClassifierKind};

use super::data::LabelledSet;
use super::learner::{InitiationClassifier, mean_abs_change};
use crate::error::LearnError;
use crate::kernels::dot;

/// The settings of one kind of linear classifier, and how it fits its weights.
pub trait LinearFit: Debug + Clone + Send {
    /// The wire kind of the learned set.
    const KIND: ClassifierKind;

    /// Polynomial degree of the features.
    fn degree(&self) -> u32;

    /// δ_max: the set holds only within this distance of a positive example.
    fn max_distance(&self) -> Option<f64>;

    fn set_max_distance(&mut self, d: Option<f64>);

    /// Checks the settings before the classifier is built.
    ///
    /// # Errors
    /// A setting out of its range.
    fn check(&self) -> Result<(), LearnError>;

    /// Refits `w` to the examples `data` holds, after new ones were added.
    ///
    /// # Errors
    /// The fit failed (the SVM's solver).
    fn fit(&self, data: &LabelledSet, w: &mut [f64]) -> Result<(), LearnError>;
}

/// A learned linear initiation set `w · φ(s) ≥ 0` (restricted to δ_max of a positive example
/// when its config says so), fitted as its config `C` says.
#[derive(Debug, Clone)]
pub struct LinearClassifier<C> {
    cfg: C,
    set: LinearSet,
}

impl<C: LinearFit> LinearClassifier<C> {
    /// An untrained classifier over states with these bounds: true everywhere.
    ///
    /// # Errors
    /// Bad bounds, too many features, or a bad setting ([`LinearFit::check`]).
    pub fn new(bounds: Vec<(f64, f64)>, cfg: C) -> Result<LinearClassifier<C>, LearnError> {
        cfg.check()?;
        let data = LabelledSet::new(bounds, cfg.degree())?;
        Ok(LinearClassifier {
            cfg,
            set: LinearSet::new(data),
        })
    }

    pub fn config(&self) -> &C {
        &self.cfg
    }

    pub fn data(&self) -> &LabelledSet {
        &self.set.data
    }

    /// The data and the weights, for a fit outside [`LinearFit::fit`].
    pub(super) fn parts(&mut self) -> (&C, &LabelledSet, &mut [f64]) {
        (&self.cfg, &self.set.data, &mut self.set.w)
    }

    fn refit(&mut self) -> Result<(), LearnError> {
        let fitted = self.cfg.fit(&self.set.data, &mut self.set.w);
        self.set.data.settle();
        fitted
    }
}

impl<C: LinearFit> InitiationClassifier for LinearClassifier<C> {
    /// Adds the point and refits.
    fn add_example(&mut self, state: &[f64], positive: bool) -> Result<(), LearnError> {
        self.set.data.push(state, positive)?;
        self.refit()
    }

    /// Adds every point and refits once; a bad point ends the batch, and the points before it
    /// are fitted.
    fn add_examples(&mut self, examples: &[(Vec<f64>, bool)]) -> Result<(), LearnError> {
        let pushed = examples
            .iter()
            .try_for_each(|(s, y)| self.set.data.push(s, *y));
        self.refit().and(pushed)
    }

    fn predict(&mut self, state: &[f64]) -> Result<bool, LearnError> {
        self.set.predict(state, self.cfg.max_distance())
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
        self.set
            .to_msg(C::KIND, self.cfg.degree(), self.cfg.max_distance())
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
        self.cfg.set_max_distance(d);
    }

    fn mark(&mut self) {
        self.set.mark();
    }

    fn weight_change(&self) -> f64 {
        self.set.weight_change()
    }
}

/// A linear decision function `w · φ(s) ≥ 0` over the features of a [`LabelledSet`].
#[derive(Debug, Clone)]
struct LinearSet {
    data: LabelledSet,
    w: Vec<f64>,
    reference: Vec<f64>,
    buf: Vec<f64>,
}

impl LinearSet {
    /// Zero weights over `data`'s features: true everywhere until trained.
    ///
    /// The set stays true everywhere until the first *positive* example: failures alone give
    /// no boundary to learn, and with the nonnegative polynomial features one negative example
    /// would already push every state's score below 0, so an option that failed once before
    /// ever succeeding could never be tried again.
    fn new(data: LabelledSet) -> LinearSet {
        let f = data.poly().len();
        LinearSet {
            data,
            w: vec![0.0; f],
            reference: Vec::new(),
            buf: vec![0.0; f],
        }
    }

    /// Whether `state` is in the set, restricted to `max_distance` of a positive example.
    fn predict(&mut self, state: &[f64], max_distance: Option<f64>) -> Result<bool, LearnError> {
        if self.score(state)? < 0.0 {
            return Ok(false);
        }
        Ok(match (self.untrained(), max_distance) {
            (false, Some(d)) => self.data.near_positive(state, d),
            _ => true,
        })
    }

    /// No positive example yet (see [`new`](Self::new)).
    fn untrained(&self) -> bool {
        self.data.positives_count() == 0
    }

    /// `w · φ(state)`, +∞ before the first positive example.
    fn score(&mut self, state: &[f64]) -> Result<f64, LearnError> {
        self.data.check(state)?;
        if self.untrained() {
            return Ok(f64::INFINITY);
        }
        self.data.featurize_into(state, &mut self.buf);
        Ok(dot(&self.w, &self.buf))
    }

    /// The weights (empty before the first positive example).
    fn weights(&self) -> &[f64] {
        if self.untrained() { &[] } else { &self.w }
    }

    /// The wire form; `Always` before the first positive example.
    fn to_msg(&self, kind: ClassifierKind, degree: u32, max_distance: Option<f64>) -> Classifier {
        if self.untrained() {
            return Classifier::always(self.data.bounds().to_vec());
        }
        Classifier {
            kind,
            degree,
            bounds: self.data.bounds().to_vec(),
            weights: self.w.clone(),
            max_distance,
            positives: if max_distance.is_some() {
                self.data.positives().to_vec()
            } else {
                Vec::new()
            },
        }
    }

    fn mark(&mut self) {
        self.reference = self.weights().to_vec();
    }

    fn weight_change(&self) -> f64 {
        mean_abs_change(self.weights(), &self.reference)
    }
}
