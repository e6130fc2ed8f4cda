//! Skills out (seed §5.2.2, §5.3.1, §5.4.1): one wire [`SkillDef`] per node of a merged skill
//! tree — the node's abstraction; its value function V(s) = w·φ(σ(s)), w the posterior mean of
//! the node's (merge-basis) statistics, as a [`LinearPolicy`] with Q(s, a) = V(s) for every
//! action (discrete actions), or a policy a(s) = W φ(σ(s)) fitted by ridge regression to the
//! demonstrated actions with λ by 10-fold cross-validation (continuous actions); an initiation
//! classifier trained on the demonstrations (positives: the states of the node's segments,
//! negatives: every other demonstration state), or for states of too many variables for its
//! polynomial features the neighbourhood of the node's demonstrated states; termination on the parent's initiation set
//! (the goal for a root); the tree as parent links.
//!
//! Which of the two a `policy` holds follows from the environment's action space (`weights[a]`
//! per discrete action, or per component of a continuous action) and is also tagged
//! (`policy:value` / `policy:actions`).

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use skillbus_learn::{ClassWeighting, InitiationClassifier, LogisticClassifier, LogisticConfig};
use skillbus_wire::msg::{
    Abstraction, Action, FourierSpec, LinearPolicy, Provenance, SkillDef, Termination, Trajectory,
};

use crate::basis::SegmentBasis;
use crate::error::CstError;
use crate::marginal::posterior_mean;
use crate::model::Model;
use crate::prior::NoisePrior;
use crate::ridge::{RidgeConfig, fit_ridge};
use crate::segment::Segment;
use crate::tree::SkillTree;

/// The environment's actions, as far as the skills' policies are concerned.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ActionShape {
    /// This many discrete actions: the policy is Q(s, a) = V(s) per allowed action.
    Discrete(usize),
    /// Continuous actions of this many components: the policy is a ridge fit per component.
    Continuous(usize),
}

/// How the skills are made and named.
#[derive(Debug, Clone, PartialEq)]
pub struct SkillsConfig {
    pub env: String,
    /// Skill ids are `{id_prefix}-n{node}`.
    pub id_prefix: String,
    /// Provenance: who made the skills, and a free-form note.
    pub agent: String,
    pub note: String,
    /// The prior of the value fit (the merge prior).
    pub value_prior: NoisePrior,
    /// The initiation classifier (seed §3.3.1's logistic regression).
    pub classifier: LogisticConfig,
    /// λ candidates and folds of the continuous-action policy fit.
    pub ridge: RidgeConfig,
    /// Scaling bounds of each state variable for the classifiers.
    pub state_bounds: Vec<(f64, f64)>,
    pub actions: ActionShape,
    /// Seed of σ's random features while fitting policies.
    pub seed: u64,
    /// Creation time of the skills (the caller's clock: this crate does no I/O).
    pub created_ms: u64,
}

impl SkillsConfig {
    /// Defaults for `env`: the classifier is the seed's logistic regression with balanced
    /// class weights (the seed's literal weighting amplifies the majority class, and a node's
    /// positives are a minority of the demonstration states), 10-fold ridge.
    pub fn new(
        env: impl Into<String>,
        id_prefix: impl Into<String>,
        value_prior: NoisePrior,
        state_bounds: Vec<(f64, f64)>,
        actions: ActionShape,
    ) -> SkillsConfig {
        SkillsConfig {
            env: env.into(),
            id_prefix: id_prefix.into(),
            agent: "cst".to_owned(),
            note: String::new(),
            value_prior,
            classifier: LogisticConfig {
                weighting: ClassWeighting::Balanced,
                ..LogisticConfig::default()
            },
            ridge: RidgeConfig::default(),
            state_bounds,
            actions,
            seed: 0,
            created_ms: 0,
        }
    }

    /// The id of tree node `node`.
    pub fn skill_id(&self, node: usize) -> String {
        format!("{}-n{node}", self.id_prefix)
    }
}

/// A demonstration and its segmentation: chain c of the tree is `demos[c]`.
#[derive(Debug, Clone, Copy)]
pub struct Demonstration<'a> {
    pub trajectory: &'a Trajectory,
    pub segments: &'a [Segment],
}

/// One skill per node of `tree`, in node order. `models[q]` is the segmenter's model q and
/// `abstractions[q]` its wire abstraction.
///
/// # Errors
/// Mismatched inputs (models, chains, states), a model whose fit basis is not a Fourier basis
/// (it cannot be written as a [`LinearPolicy`]), non-continuous actions under
/// [`ActionShape::Continuous`], or a failed fit.
pub fn skill_defs(
    tree: &SkillTree,
    models: &[Model],
    abstractions: &[Abstraction],
    demos: &[Demonstration<'_>],
    config: &SkillsConfig,
) -> Result<Vec<SkillDef>, CstError> {
    if models.len() != abstractions.len() {
        return Err(CstError::Request(format!(
            "{} models for {} abstractions",
            models.len(),
            abstractions.len()
        )));
    }
    if demos.len() != tree.chains() {
        return Err(CstError::Request(format!(
            "{} demonstrations for a tree of {} chains",
            demos.len(),
            tree.chains()
        )));
    }
    (0..tree.nodes().len())
        .map(|i| skill_def(tree, i, models, abstractions, demos, config))
        .collect()
}

fn skill_def(
    tree: &SkillTree,
    i: usize,
    models: &[Model],
    abstractions: &[Abstraction],
    demos: &[Demonstration<'_>],
    config: &SkillsConfig,
) -> Result<SkillDef, CstError> {
    let fail = |reason: String| CstError::Skill { node: i, reason };
    let node = &tree.nodes()[i];
    let (model, abs) = match (models.get(node.model), abstractions.get(node.model)) {
        (Some(m), Some(a)) => (m, a),
        _ => return Err(fail(format!("model {} out of range", node.model))),
    };
    let basis = model.merge_basis().unwrap_or(model.segment_basis());
    let SegmentBasis::Fourier(fourier) = basis else {
        return Err(fail(format!(
            "model {} fits a polynomial basis, not a Fourier one",
            model.name()
        )));
    };
    let spec = fourier.spec();
    let mut abstraction = abs.clone();
    abstraction.fourier = spec;
    let mut segments = Vec::with_capacity(node.members.len());
    for &(c, k) in &node.members {
        let seg = demos
            .get(c)
            .and_then(|d| d.segments.get(k).map(|s| (d, s)))
            .ok_or_else(|| {
                fail(format!(
                    "member (chain {c}, segment {k}) not in the demonstrations"
                ))
            })?;
        segments.push(seg);
    }
    let policy = match config.actions {
        ActionShape::Discrete(n) => {
            let w = posterior_mean(&node.stats, &config.value_prior)?;
            let actions = abs.actions.as_ref().map_or(n, Vec::len);
            LinearPolicy {
                fourier: spec,
                weights: vec![w.as_slice().to_vec(); actions],
            }
        }
        ActionShape::Continuous(_) => {
            action_policy(model, basis, spec, &segments, config).map_err(|e| fail(e.to_string()))?
        }
    };
    let initiation = initiation(i, &node.members, demos, config)?;
    let parent = node.parent.map(|p| config.skill_id(p));
    let mut trajectories: Vec<String> = Vec::new();
    let mut spans = Vec::new();
    for (d, s) in &segments {
        if !trajectories.contains(&d.trajectory.id) {
            trajectories.push(d.trajectory.id.clone());
        }
        spans.push(format!("{}[{}..{})", d.trajectory.id, s.start, s.end));
    }
    let kind = match config.actions {
        ActionShape::Discrete(_) => "policy:value",
        ActionShape::Continuous(_) => "policy:actions",
    };
    Ok(SkillDef {
        id: config.skill_id(i),
        name: format!("{} {}", abs.name, config.skill_id(i)),
        version: 1,
        env: config.env.clone(),
        abstraction,
        policy,
        initiation,
        termination: parent
            .clone()
            .map_or(Termination::Goal, Termination::InitiationOf),
        parent,
        tags: vec!["cst".to_owned(), kind.to_owned()],
        provenance: Provenance {
            agent: config.agent.clone(),
            trajectories,
            note: format!(
                "{}{}CST tree node {i}: model {}, segments {}",
                config.note,
                if config.note.is_empty() { "" } else { "; " },
                model.name(),
                spans.join(", ")
            ),
        },
        created_ms: config.created_ms,
        replay: None,
    })
}

/// a(s) = W φ(σ(s)) by ridge regression over the node's segments (seed §5.4.1); the constant
/// demonstrated action for a node of one step.
fn action_policy(
    model: &Model,
    basis: &SegmentBasis,
    spec: FourierSpec,
    segments: &[(&Demonstration<'_>, &Segment)],
    config: &SkillsConfig,
) -> Result<LinearPolicy, CstError> {
    let mut rng = ChaCha8Rng::seed_from_u64(config.seed);
    let (mut features, mut targets) = (Vec::new(), Vec::new());
    for (d, s) in segments {
        for t in s.start..s.end {
            let (Some(state), Some(action)) =
                (d.trajectory.states.get(t), d.trajectory.actions.get(t))
            else {
                return Err(CstError::Request(format!(
                    "trajectory {} has no step {t}",
                    d.trajectory.id
                )));
            };
            let Action::Continuous(a) = action else {
                return Err(CstError::Request(format!(
                    "trajectory {} step {t}: a discrete action for a continuous policy fit",
                    d.trajectory.id
                )));
            };
            let sigma = match model.abstraction() {
                Some(map) => map.map(state, &mut rng)?,
                None => state.clone(),
            };
            features.push(basis.eval(&sigma));
            targets.push(a.clone());
        }
    }
    // One demonstrated step (a one-step segment) cannot be cross-validated: the policy is its
    // action, on the basis's constant feature.
    if let ([phi], [action]) = (features.as_slice(), targets.as_slice())
        && phi.first() == Some(&1.0)
    {
        let weights = action
            .iter()
            .map(|&a| {
                let mut w = vec![0.0; phi.len()];
                w[0] = a;
                w
            })
            .collect();
        return Ok(LinearPolicy {
            fourier: spec,
            weights,
        });
    }
    let fit = fit_ridge(&features, &targets, &config.ridge)?;
    Ok(LinearPolicy {
        fourier: spec,
        weights: fit.weights,
    })
}

/// The labelled states a node's initiation classifier is trained on (seed §5.3.1): every state
/// of every demonstration, positive when it lies in one of `members`' segments (chain,
/// segment index), negative otherwise.
pub fn initiation_examples(
    members: &[(usize, usize)],
    demos: &[Demonstration<'_>],
) -> Vec<(Vec<f64>, bool)> {
    let mut examples = Vec::new();
    for (c, d) in demos.iter().enumerate() {
        let n = d.trajectory.states.len();
        let mut positive = vec![false; n];
        for &(mc, k) in members {
            if let Some(s) = d.segments.get(k).filter(|_| mc == c) {
                positive[s.start.min(n)..s.end.min(n)].fill(true);
            }
        }
        examples.extend(d.trajectory.states.iter().cloned().zip(positive));
    }
    examples
}

/// Most tensor-polynomial features an initiation classifier may have. Beyond it (the Red
/// Room's 40 state variables make 3⁴⁰ at degree 2) the initiation set is the neighbourhood of
/// the demonstrated states instead ([`neighbourhood`]).
pub const MAX_CLASSIFIER_FEATURES: usize = 1 << 14;
/// Most demonstrated states a neighbourhood initiation set keeps.
pub const MAX_NEIGHBOURHOOD_POSITIVES: usize = 256;

/// Logistic initiation classifier trained on [`initiation_examples`] in one batch; where the
/// state has too many variables for a polynomial classifier, [`neighbourhood`].
fn initiation(
    node: usize,
    members: &[(usize, usize)],
    demos: &[Demonstration<'_>],
    config: &SkillsConfig,
) -> Result<skillbus_wire::msg::Classifier, CstError> {
    let examples = initiation_examples(members, demos);
    if !examples.iter().any(|(_, y)| *y) {
        return Err(CstError::Skill {
            node,
            reason: "no positive examples for the initiation classifier".to_owned(),
        });
    }
    let features = (config.classifier.degree as usize + 1)
        .checked_pow(u32::try_from(config.state_bounds.len()).unwrap_or(u32::MAX));
    if features.is_none_or(|n| n > MAX_CLASSIFIER_FEATURES) {
        return Ok(neighbourhood(&examples, &config.state_bounds));
    }
    let mut c = LogisticClassifier::new(config.state_bounds.clone(), config.classifier)?;
    c.add_examples(&examples)?;
    Ok(c.to_msg())
}

/// An initiation set of high-dimensional states: every state within δ (Euclidean, raw state)
/// of one of at most [`MAX_NEIGHBOURHOOD_POSITIVES`] demonstrated states of the node, evenly
/// spaced along the demonstrations, δ the largest distance from a demonstrated state to its
/// nearest kept one (so every demonstrated state is accepted).
pub fn neighbourhood(
    examples: &[(Vec<f64>, bool)],
    bounds: &[(f64, f64)],
) -> skillbus_wire::msg::Classifier {
    let positives: Vec<&Vec<f64>> = examples
        .iter()
        .filter(|(_, y)| *y)
        .map(|(s, _)| s)
        .collect();
    let step = positives.len().div_ceil(MAX_NEIGHBOURHOOD_POSITIVES).max(1);
    let kept: Vec<Vec<f64>> = positives
        .iter()
        .step_by(step)
        .map(|p| (*p).clone())
        .collect();
    let distance = |a: &[f64], b: &[f64]| {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y) * (x - y))
            .sum::<f64>()
            .sqrt()
    };
    let delta = positives
        .iter()
        .map(|p| {
            kept.iter()
                .map(|k| distance(p, k))
                .fold(f64::INFINITY, f64::min)
        })
        .fold(0.0, f64::max);
    let mut c = skillbus_wire::msg::Classifier::always(bounds.to_vec());
    c.max_distance = Some(delta);
    c.positives = kept;
    c
}
