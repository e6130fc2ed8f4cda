//! Class weights for initiation-set training (seed §3.3.1).

/// How each example is weighted by its class.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ClassWeighting {
    /// Exactly as the seed (§3.3.1) words it: "each positive example was weighted by f₊ (the
    /// fraction of positive examples in the data set) and each negative example by f₋ (the
    /// fraction of negative examples)". NOTE: this looks inverted. Weighting a class by its own
    /// frequency gives the classes total weights N f₊² and N f₋², which *amplifies* the
    /// majority class, while the stated aim is "to balance positive and negative examples";
    /// [`Balanced`](Self::Balanced) is the weighting that does that. Kept as the default of
    /// the logistic classifier because it is what the seed says.
    Seed,
    /// Positives weighted by f₋ and negatives by f₊, so both classes weigh N f₊ f₋ in total
    /// (equivalent to 1/f per class up to a constant). With a single class, weight 1.
    Balanced,
    /// Every example weighs 1.
    Uniform,
}

impl ClassWeighting {
    /// (weight of a positive, weight of a negative) for class fractions (f₊, f₋).
    pub fn weights(self, f_pos: f64, f_neg: f64) -> (f64, f64) {
        match self {
            ClassWeighting::Seed => (f_pos, f_neg),
            ClassWeighting::Balanced if f_pos > 0.0 && f_neg > 0.0 => (f_neg, f_pos),
            ClassWeighting::Balanced | ClassWeighting::Uniform => (1.0, 1.0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weights_by_hand() {
        assert_eq!(ClassWeighting::Seed.weights(0.25, 0.75), (0.25, 0.75));
        assert_eq!(ClassWeighting::Balanced.weights(0.25, 0.75), (0.75, 0.25));
        assert_eq!(ClassWeighting::Balanced.weights(1.0, 0.0), (1.0, 1.0));
        assert_eq!(ClassWeighting::Uniform.weights(0.25, 0.75), (1.0, 1.0));
    }
}
