//! The initiation set of an admitted option: the seed's weighted logistic classifier (§3.3.1)
//! once it has seen both a success and a failure; before that, the neighbourhood (δ_max) of
//! the states from which its target was triggered during gestation and of the states of its
//! successful executions — less, before the first success, the neighbourhood of the states it
//! failed from (the seed's negatives).
//!
//! Why the second part: the seed initialises the set to "true everywhere". Taken literally,
//! with the positive polynomial kernel, the first failed execution makes the logistic set empty
//! forever; kept true everywhere until a first success instead, the optimistic Q(s, o) makes the
//! task run the untrained option from far away again and again (measured on the first Pinball
//! instance: about 200 failed 250-step executions in a row, with no policy learning, since
//! failed executions are discarded and a running option learns nothing off-policy). Starting
//! it only near where its target is known to be one step away gives it its first successes,
//! and the set then grows outwards from them (one class alone has no boundary: with successes
//! only, the logistic set is everywhere). Once both classes are present the classifier alone
//! decides, as the seed describes.
//!
//! Without the failures cut out, an option that has not yet succeeded keeps its whole
//! starting neighbourhood however often it fails there: on the first Pinball instance at
//! b_max = 3 such options failed about 20 times an episode by episode 240 (250 steps each) and
//! the trees grew to about 90 options.

use skillbus_learn::classifier::PointIndex;
use skillbus_learn::{InitiationClassifier, LearnError, LogisticClassifier};
use skillbus_wire::msg::Classifier;

/// See the module docs.
#[derive(Debug, Clone)]
pub struct ChainInitiation {
    inner: LogisticClassifier,
    triggers: PointIndex,
    radius: f64,
    early_negatives: bool,
}

impl ChainInitiation {
    /// `classifier` (untrained), usable within `radius` of `triggers` until its first positive
    /// example.
    pub fn new(classifier: LogisticClassifier, triggers: Vec<Vec<f64>>, radius: f64) -> Self {
        let mut index = PointIndex::new();
        for t in triggers {
            index.push(t);
        }
        ChainInitiation {
            inner: classifier,
            triggers: index,
            radius,
            early_negatives: true,
        }
    }

    /// Whether, before the first success, the states failed from are cut out (default true).
    pub fn set_early_negatives(&mut self, on: bool) {
        self.early_negatives = on;
    }

    /// (No positive example yet, positives only.)
    fn classes(&self) -> (bool, bool) {
        let data = self.inner.data();
        let pos = data.positives_count();
        (pos == 0, pos > 0 && pos == data.seen())
    }

    fn near_known(&mut self, state: &[f64]) -> bool {
        self.triggers.any_within(state, self.radius) || self.inner.near_positive(state, self.radius)
    }
}

impl InitiationClassifier for ChainInitiation {
    fn add_example(&mut self, state: &[f64], positive: bool) -> Result<(), LearnError> {
        self.inner.add_example(state, positive)
    }

    fn add_examples(&mut self, examples: &[(Vec<f64>, bool)]) -> Result<(), LearnError> {
        self.inner.add_examples(examples)
    }

    fn predict(&mut self, state: &[f64]) -> Result<bool, LearnError> {
        match self.classes() {
            (true, _) => {
                // Validate the state as the classifier would.
                self.inner.score(state)?;
                let failed_here =
                    self.early_negatives && self.inner.near_negative(state, self.radius);
                Ok(!failed_here && self.near_known(state))
            }
            // Successes only: the classifier (true everywhere on one class, or within δ_max of
            // its positives once restricted), and near the triggers.
            (false, true) => Ok(self.inner.predict(state)? || self.near_known(state)),
            (false, false) => self.inner.predict(state),
        }
    }

    fn score(&mut self, state: &[f64]) -> Result<f64, LearnError> {
        self.inner.score(state)
    }

    fn examples(&self) -> usize {
        self.inner.examples()
    }

    fn weights(&self) -> &[f64] {
        self.inner.weights()
    }

    fn to_msg(&self) -> Classifier {
        self.inner.to_msg()
    }

    fn bound_training(&mut self, per_class: Option<usize>) {
        self.inner.bound_training(per_class);
    }

    fn near_negative(&mut self, state: &[f64], d: f64) -> bool {
        self.inner.near_negative(state, d)
    }

    fn near_positive(&mut self, state: &[f64], d: f64) -> bool {
        self.inner.near_positive(state, d)
    }

    fn forget_positives_near(&mut self, state: &[f64], d: f64) -> usize {
        self.inner.forget_positives_near(state, d)
    }

    fn set_max_distance(&mut self, d: Option<f64>) {
        self.inner.set_max_distance(d);
    }

    fn mark(&mut self) {
        self.inner.mark();
    }

    fn weight_change(&self) -> f64 {
        self.inner.weight_change()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use skillbus_learn::LogisticConfig;

    #[test]
    fn near_triggers_until_the_first_success() {
        let c = LogisticClassifier::new(vec![(0.0, 1.0); 2], LogisticConfig::default()).unwrap();
        let mut i = ChainInitiation::new(c, vec![vec![0.9, 0.9]], 0.1);
        assert!(i.predict(&[0.85, 0.9]).unwrap());
        assert!(!i.predict(&[0.2, 0.2]).unwrap());
        // Failures alone cut their neighbourhood out, and open nothing new...
        let mut f = i.clone();
        f.add_example(&[0.85, 0.9], false).unwrap();
        assert!(!f.predict(&[0.2, 0.2]).unwrap());
        assert!(!f.predict(&[0.9, 0.9]).unwrap());
        assert!(f.predict(&[0.96, 0.92]).unwrap(), "0.11 from the failure");
        // ...or, without early negatives, change nothing.
        f.set_early_negatives(false);
        assert!(f.predict(&[0.9, 0.9]).unwrap());
        assert!(!f.predict(&[0.2, 0.2]).unwrap());
        // Successes only: the classifier is true everywhere on one class (the seed's set)...
        let succ = [(vec![0.9, 0.9], true), (vec![0.8, 0.85], true)];
        let mut open = i.clone();
        open.add_examples(&succ).unwrap();
        assert!(open.predict(&[0.75, 0.8]).unwrap());
        assert!(
            open.predict(&[0.2, 0.2]).unwrap(),
            "one class: true everywhere"
        );
        // ...and, restricted to δ_max, near the successes and the triggers.
        i.set_max_distance(Some(0.1));
        i.add_examples(&succ).unwrap();
        assert!(i.predict(&[0.75, 0.8]).unwrap());
        assert!(!i.predict(&[0.6, 0.6]).unwrap());
        i.set_max_distance(None);
        // Both classes: the classifier decides (positives near (0.9, 0.9), negatives far).
        i.add_example(&[0.1, 0.1], false).unwrap();
        assert!(i.predict(&[0.6, 0.6]).unwrap());
        assert!(i.predict(&[0.9, 0.9]).unwrap());
        assert!(!i.predict(&[0.1, 0.15]).unwrap());
        assert!(i.predict(&[f64::NAN, 0.0]).is_err());
    }
}
