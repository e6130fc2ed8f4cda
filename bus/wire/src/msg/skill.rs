//! Skills as data: abstractions, value-function policies, initiation classifiers, skill definitions.

use serde::{Deserialize, Serialize};

/// Which Fourier basis (seed §2.1.1 and §4.2.2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
pub enum FourierKind {
    /// All coefficient vectors c ∈ {0..n}^m: (n+1)^m terms.
    Full,
    /// One variable at a time: m·(n+1) terms.
    Independent,
}

/// A Fourier basis over an abstraction's features.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct FourierSpec {
    pub order: u32,
    pub kind: FourierKind,
}

impl FourierSpec {
    /// Number of basis functions over `inputs` variables: (n+1)^m for the full basis, m·(n+1)
    /// for the independent one; `None` if that does not fit in memory's address space.
    pub fn num_features(&self, inputs: usize) -> Option<usize> {
        let per_var = (self.order as usize).checked_add(1)?;
        match self.kind {
            FourierKind::Full => per_var.checked_pow(u32::try_from(inputs).ok()?),
            FourierKind::Independent => per_var.checked_mul(inputs),
        }
    }
}

/// One feature of the abstract state, computed from the full state.
///
/// `Gated` was added after the first release of the v1 schemas (for the Continuous Playroom's
/// task features, seed §4.2). The change is additive: every payload written before it decodes
/// unchanged, so the schema versions stay at 1; a decoder built before it refuses a payload that
/// uses `Gated` with a decode error (logged and counted, never a crash).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub enum StateFeature {
    /// State variable `i`, with its declared bounds.
    Var(u32),
    /// `state[a] - state[b]`.
    Diff(u32, u32),
    /// A uniform random value in [0, 1] drawn each step (a deliberately useless feature).
    Random,
    /// `feature` while state variable `var` lies in `[low, high]` (both ends included), the
    /// constant `otherwise` elsewhere.
    ///
    /// A conjunction of conditions is a gate inside a gate (with the same `otherwise`): the
    /// Playroom's "Δx of hand and ball while the light is on and the music off" is
    /// `Gated { Gated { Diff(hand_x, ball_x), light ∈ [1, 1] }, music ∈ [0, 0] }`. Binary
    /// flags are exactly `0.0` or `1.0`, so `low == high` tests a flag. The feature is
    /// evaluated (a `Random` one draws its value) whether or not the gate is open, so the draws
    /// do not depend on the state. Consumers limit the nesting depth (see `skillbus-learn`).
    Gated {
        feature: Box<StateFeature>,
        var: u32,
        low: f64,
        high: f64,
        otherwise: f64,
    },
}

impl StateFeature {
    /// `feature` while `state[var] == value`, `otherwise` elsewhere.
    pub fn gated_eq(feature: StateFeature, var: u32, value: f64, otherwise: f64) -> StateFeature {
        StateFeature::Gated {
            feature: Box::new(feature),
            var,
            low: value,
            high: value,
            otherwise,
        }
    }

    /// Every state variable the feature reads (gate variables included), in reading order; a
    /// variable may appear more than once.
    pub fn variables(&self) -> Vec<u32> {
        let mut out = Vec::new();
        self.collect_variables(&mut out);
        out
    }

    fn collect_variables(&self, out: &mut Vec<u32>) {
        match self {
            StateFeature::Var(a) => out.push(*a),
            StateFeature::Diff(a, b) => out.extend([*a, *b]),
            StateFeature::Random => {}
            StateFeature::Gated { feature, var, .. } => {
                feature.collect_variables(out);
                out.push(*var);
            }
        }
    }
}

/// `s3`, `s0-s5`, `random`, and `(s0-s6 if s16 in [1, 1] else -1)` for a gate.
impl std::fmt::Display for StateFeature {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            StateFeature::Var(i) => write!(f, "s{i}"),
            StateFeature::Diff(i, j) => write!(f, "s{i}-s{j}"),
            StateFeature::Random => f.write_str("random"),
            StateFeature::Gated {
                feature,
                var,
                low,
                high,
                otherwise,
            } => write!(
                f,
                "({feature} if s{var} in [{low}, {high}] else {otherwise})"
            ),
        }
    }
}

/// An abstraction (seed ch. 4): σ as features of the full state, τ as an action subset, and the
/// Fourier basis a value function over it uses.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Abstraction {
    pub name: String,
    pub features: Vec<StateFeature>,
    /// Bounds of each feature, for scaling to [0, 1].
    pub bounds: Vec<(f64, f64)>,
    /// Allowed actions; `None` means all.
    pub actions: Option<Vec<u32>>,
    pub fourier: FourierSpec,
}

/// A linear action-value function: one weight vector per action over a Fourier basis of an
/// abstraction. Acting greedily with respect to it is the skill's policy.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct LinearPolicy {
    pub fourier: FourierSpec,
    /// `weights[a]` has one entry per basis function.
    pub weights: Vec<Vec<f64>>,
}

/// Kind of initiation-set classifier.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
pub enum ClassifierKind {
    /// True everywhere (before any data).
    Always,
    /// Weighted logistic regression over polynomial features.
    Logistic,
    /// Soft-margin linear SVM over polynomial features.
    Svm,
}

/// An initiation-set classifier: a linear decision function over full tensor-product polynomial
/// features of the environment state (seed §3.3.1).
///
/// Each state variable `i` is scaled to `[0, 1]` by `bounds[i]` (clamped), the features are all
/// products `Π x_i^{a_i}` with `a_i ∈ 0..=degree` ((degree+1)^inputs of them, enumerated
/// lexicographically with the last variable fastest; the all-zero exponent is the constant), and
/// the classifier accepts a state when `weights · φ(x) ≥ 0` and, with `max_distance`, the raw
/// state lies within that Euclidean distance of one of `positives`. `Always` accepts every state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Classifier {
    pub kind: ClassifierKind,
    /// Degree of the full tensor polynomial features.
    pub degree: u32,
    /// Scaling bounds of each input variable (one per state variable).
    pub bounds: Vec<(f64, f64)>,
    pub weights: Vec<f64>,
    /// Accept only within this Euclidean distance of a stored positive example (seed δ_max).
    pub max_distance: Option<f64>,
    /// Positive examples (raw states) kept for the `max_distance` constraint.
    pub positives: Vec<Vec<f64>>,
}

impl Classifier {
    /// A classifier that accepts every state over `bounds` (before any data).
    pub fn always(bounds: Vec<(f64, f64)>) -> Classifier {
        Classifier {
            kind: ClassifierKind::Always,
            degree: 0,
            bounds,
            weights: vec![],
            max_distance: None,
            positives: vec![],
        }
    }

    /// Number of input variables.
    pub fn inputs(&self) -> usize {
        self.bounds.len()
    }

    /// Number of polynomial features (and so of weights, except for `Always`).
    pub fn num_features(&self) -> Option<usize> {
        (self.degree as usize)
            .checked_add(1)?
            .checked_pow(u32::try_from(self.inputs()).ok()?)
    }
}

/// Where a skill ends: the target event it was built to reach.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub enum Termination {
    /// The task's end-of-episode event.
    Goal,
    /// Reaching the initiation set of another skill.
    InitiationOf(String),
    /// The end of a CST segment, described by a classifier over its final states.
    Region(Classifier),
}

/// Who made a skill and from what.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Provenance {
    pub agent: String,
    pub trajectories: Vec<String>,
    pub note: String,
}

/// A skill: abstraction, policy, initiation set, termination, place in the tree, provenance.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct SkillDef {
    pub id: String,
    pub name: String,
    pub version: u32,
    pub env: String,
    pub abstraction: Abstraction,
    pub policy: LinearPolicy,
    pub initiation: Classifier,
    pub termination: Termination,
    pub parent: Option<String>,
    pub tags: Vec<String>,
    pub provenance: Provenance,
    /// Creation time, milliseconds since the Unix epoch.
    pub created_ms: u64,
    /// A replay policy fitted to a demonstration, for skills replayed rather than acted on
    /// greedily (the Red Room's manipulation skills, seed §6.1.1); `None` for most skills.
    #[serde(default)]
    pub replay: Option<SplinePolicy>,
}

/// A linear spline through points of a skill's abstraction (one value per abstraction
/// feature), replayed from the first knot to the last.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct SplinePolicy {
    pub knots: Vec<Vec<f64>>,
}

/// A skill tree: skills linked by their `parent` ids.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct SkillTree {
    pub env: String,
    pub skills: Vec<SkillDef>,
}

#[cfg(test)]
mod tests {
    use super::*;

    fn playroom_like() -> StateFeature {
        StateFeature::gated_eq(
            StateFeature::gated_eq(StateFeature::Diff(4, 14), 16, 1.0, -1.0),
            17,
            0.0,
            -1.0,
        )
    }

    #[test]
    fn gated_features_list_their_variables_and_print() {
        let g = playroom_like();
        assert_eq!(g.variables(), vec![4, 14, 16, 17]);
        assert_eq!(StateFeature::Var(3).variables(), vec![3]);
        assert_eq!(StateFeature::Random.variables(), Vec::<u32>::new());
        assert_eq!(
            g.to_string(),
            "((s4-s14 if s16 in [1, 1] else -1) if s17 in [0, 0] else -1)"
        );
        assert_eq!(StateFeature::Diff(0, 5).to_string(), "s0-s5");
        assert_eq!(StateFeature::Random.to_string(), "random");
    }

    #[test]
    fn gated_features_survive_the_codec_and_old_payloads_still_decode() {
        use crate::codec::{decode, encode};
        use crate::msg::Message;
        let abs = |features: Vec<StateFeature>| Abstraction {
            name: "a".into(),
            bounds: vec![(-1.0, 1.0); features.len()],
            features,
            actions: None,
            fourier: FourierSpec {
                order: 3,
                kind: FourierKind::Independent,
            },
        };
        let schema = Abstraction::schema_id();
        let new = abs(vec![
            StateFeature::Var(1),
            StateFeature::Diff(2, 3),
            StateFeature::Random,
            playroom_like(),
        ]);
        let back: Abstraction = decode(Some(&schema), &encode(&new).unwrap()).unwrap();
        assert_eq!(back, new);
        // Payloads of the pre-`Gated` variants are unchanged by the new variant.
        let old = abs(new.features[..3].to_vec());
        let back: Abstraction = decode(Some(&schema), &encode(&old).unwrap()).unwrap();
        assert_eq!(back, old);
        let mut cbor = Vec::new();
        ciborium::into_writer(&old, &mut cbor).unwrap();
        assert_eq!(decode::<Abstraction>(Some(&schema), &cbor).unwrap(), old);
    }
}
