//! What the learned initiation classifiers share: the labelled data, the weights over its
//! polynomial features, the δ_max restriction and the convergence reference. Only the fit —
//! logistic sweeps or the SVM's QP — differs between them.

use skillbus_bus::msg::{Classifier, ClassifierKind};

use super::data::LabelledSet;
use super::learner::mean_abs_change;
use crate::error::LearnError;
use crate::kernels::dot;

/// A linear decision function `w · φ(s) ≥ 0` over the features of a [`LabelledSet`].
#[derive(Debug, Clone)]
pub(super) struct LinearSet {
    pub(super) data: LabelledSet,
    pub(super) w: Vec<f64>,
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
    pub(super) fn new(data: LabelledSet) -> LinearSet {
        let f = data.poly().len();
        LinearSet {
            data,
            w: vec![0.0; f],
            reference: Vec::new(),
            buf: vec![0.0; f],
        }
    }

    /// Whether `state` is in the set, restricted to `max_distance` of a positive example.
    pub(super) fn predict(
        &mut self,
        state: &[f64],
        max_distance: Option<f64>,
    ) -> Result<bool, LearnError> {
        if self.score(state)? < 0.0 {
            return Ok(false);
        }
        Ok(match (self.untrained(), max_distance) {
            (false, Some(d)) => self.data.near_positive(state, d),
            _ => true,
        })
    }

    /// No positive example yet (see [`new`](Self::new)).
    pub(super) fn untrained(&self) -> bool {
        self.data.positives_count() == 0
    }

    /// `w · φ(state)`, +∞ before the first positive example.
    pub(super) fn score(&mut self, state: &[f64]) -> Result<f64, LearnError> {
        self.data.check(state)?;
        if self.untrained() {
            return Ok(f64::INFINITY);
        }
        self.data.featurize_into(state, &mut self.buf);
        Ok(dot(&self.w, &self.buf))
    }

    /// The weights (empty before the first positive example).
    pub(super) fn weights(&self) -> &[f64] {
        if self.untrained() { &[] } else { &self.w }
    }

    /// The wire form; `Always` before the first positive example.
    pub(super) fn to_msg(
        &self,
        kind: ClassifierKind,
        degree: u32,
        max_distance: Option<f64>,
    ) -> Classifier {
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

    pub(super) fn mark(&mut self) {
        self.reference = self.weights().to_vec();
    }

    pub(super) fn weight_change(&self) -> f64 {
        mean_abs_change(self.weights(), &self.reference)
    }
}
