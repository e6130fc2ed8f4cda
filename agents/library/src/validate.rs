//! Validation of a skill against the spec of its environment: what the store refuses, and why.
//!
//! A skill is stored only if its names are key chunks, every number is finite, its policy has
//! one weight vector per action of the right basis size, its abstraction reads existing state
//! variables and actions, and its initiation (and region termination) classifiers take the
//! environment's state variables with the right number of weights; a replay spline, when it
//! has one, has knots of the abstraction's size.

use skillbus_bus::Name;
use skillbus_bus::msg::{
    ActionSpace, Classifier, ClassifierKind, EnvSpec, SkillDef, StateFeature, Termination,
};

/// Why a skill was refused. [`Rejection::kind`] is the stable name it is counted under.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Rejection {
    #[error("undecodable SkillDef: {0}")]
    Undecodable(String),
    #[error("{0}")]
    BadName(String),
    #[error("{what} is not finite ({value})")]
    NonFinite { what: String, value: f64 },
    #[error("{0}")]
    PolicyShape(String),
    #[error("{0}")]
    ClassifierShape(String),
    #[error("{what} takes {got} inputs but env {env} has {expected} state variables")]
    ClassifierInputs {
        what: &'static str,
        got: usize,
        expected: usize,
        env: String,
    },
    #[error("{0}")]
    Abstraction(String),
    #[error(
        "unknown env {0}: no simulator answered on its sim/{0}/spec and none was registered on library/env/{0}"
    )]
    UnknownEnv(String),
    #[error(
        "skill {id} version {version} is already stored with different content (versions are append-only; publish version {next})"
    )]
    VersionConflict { id: String, version: u32, next: u32 },
    #[error("{0}")]
    Version(String),
    #[error("published on {key} but the SkillDef's id is {id}")]
    KeyMismatch { key: String, id: String },
}

impl Rejection {
    /// The stable name this rejection is counted under.
    pub fn kind(&self) -> &'static str {
        match self {
            Rejection::Undecodable(_) => "undecodable",
            Rejection::BadName(_) => "bad_name",
            Rejection::NonFinite { .. } => "non_finite",
            Rejection::PolicyShape(_) => "policy_shape",
            Rejection::ClassifierShape(_) => "classifier_shape",
            Rejection::ClassifierInputs { .. } => "classifier_inputs",
            Rejection::Abstraction(_) => "abstraction",
            Rejection::UnknownEnv(_) => "unknown_env",
            Rejection::VersionConflict { .. } => "version_conflict",
            Rejection::Version(_) => "version",
            Rejection::KeyMismatch { .. } => "key_mismatch",
        }
    }

    /// Every kind, in a fixed order (for statistics).
    pub const KINDS: &'static [&'static str] = &[
        "undecodable",
        "bad_name",
        "non_finite",
        "policy_shape",
        "classifier_shape",
        "classifier_inputs",
        "abstraction",
        "unknown_env",
        "version_conflict",
        "version",
        "key_mismatch",
    ];
}

/// Checks the names of `def` (id, env, parent, termination target) as key chunks.
pub fn check_names(def: &SkillDef) -> Result<(), Rejection> {
    let bad = |e: skillbus_bus::KeyError| Rejection::BadName(e.to_string());
    Name::new("skill", def.id.as_str()).map_err(bad)?;
    Name::new("env", def.env.as_str()).map_err(bad)?;
    if let Some(p) = &def.parent {
        Name::new("parent skill", p.as_str()).map_err(bad)?;
        if *p == def.id {
            return Err(Rejection::BadName(format!(
                "skill {} is its own parent",
                def.id
            )));
        }
    }
    if let Termination::InitiationOf(target) = &def.termination {
        Name::new("termination target skill", target.as_str()).map_err(bad)?;
    }
    Ok(())
}

/// Checks `def` against the spec of its environment. Names are checked too.
pub fn validate(def: &SkillDef, spec: &EnvSpec) -> Result<(), Rejection> {
    check_names(def)?;
    check_finite(def)?;
    let vars = spec.variables.len();
    let env_actions = match &spec.actions {
        ActionSpace::Discrete { names } => Some(names.len()),
        ActionSpace::Continuous { .. } => None,
    };
    let abs = &def.abstraction;
    if abs.bounds.len() != abs.features.len() {
        return Err(Rejection::Abstraction(format!(
            "abstraction {} has {} features but {} bounds",
            abs.name,
            abs.features.len(),
            abs.bounds.len()
        )));
    }
    for (i, f) in abs.features.iter().enumerate() {
        let used = StateFeature::variables(f);
        if let Some(v) = used.iter().find(|&&v| v as usize >= vars) {
            return Err(Rejection::Abstraction(format!(
                "abstraction {} feature {i} reads state variable {v}, env {} has {vars}",
                abs.name, def.env
            )));
        }
    }
    if let (Some(actions), Some(n)) = (&abs.actions, env_actions)
        && let Some(a) = actions.iter().find(|&&a| a as usize >= n)
    {
        return Err(Rejection::Abstraction(format!(
            "abstraction {} allows action {a}, env {} has {n}",
            abs.name, def.env
        )));
    }
    check_policy(def, env_actions)?;
    check_replay(def)?;
    check_classifier("initiation classifier", &def.initiation, vars, &def.env)?;
    if let Termination::Region(c) = &def.termination {
        check_classifier("termination region classifier", c, vars, &def.env)?;
    }
    Ok(())
}

fn check_policy(def: &SkillDef, env_actions: Option<usize>) -> Result<(), Rejection> {
    let p = &def.policy;
    let inputs = def.abstraction.features.len();
    let expected = p.fourier.num_features(inputs).ok_or_else(|| {
        Rejection::PolicyShape(format!(
            "policy basis (order {}, {:?}) over {inputs} features is too large",
            p.fourier.order, p.fourier.kind
        ))
    })?;
    // Weights are per allowed action of the abstraction, or per action of the environment.
    let allowed = def.abstraction.actions.as_ref().map(Vec::len);
    let counts: Vec<usize> = [allowed, env_actions].into_iter().flatten().collect();
    if p.weights.is_empty() || (!counts.is_empty() && !counts.contains(&p.weights.len())) {
        return Err(Rejection::PolicyShape(format!(
            "policy has weights for {} actions, expected {}",
            p.weights.len(),
            match (allowed, env_actions) {
                (Some(a), Some(e)) if a != e =>
                    format!("{a} (the abstraction's actions) or {e} (the env's)"),
                (Some(a), _) => a.to_string(),
                (None, Some(e)) => e.to_string(),
                (None, None) => "at least 1".to_owned(),
            }
        )));
    }
    if let Some((a, w)) = p
        .weights
        .iter()
        .enumerate()
        .find(|(_, w)| w.len() != expected)
    {
        return Err(Rejection::PolicyShape(format!(
            "policy weights for action {a} have {} entries, the Fourier basis (order {}, {:?}) over {inputs} abstraction features has {expected}",
            w.len(),
            p.fourier.order,
            p.fourier.kind
        )));
    }
    Ok(())
}

/// A replay spline has knots, each a point of the skill's abstraction.
fn check_replay(def: &SkillDef) -> Result<(), Rejection> {
    let Some(replay) = &def.replay else {
        return Ok(());
    };
    let inputs = def.abstraction.features.len();
    if replay.knots.is_empty() {
        return Err(Rejection::PolicyShape("replay spline has no knots".into()));
    }
    if let Some((k, knot)) = replay
        .knots
        .iter()
        .enumerate()
        .find(|(_, k)| k.len() != inputs)
    {
        return Err(Rejection::PolicyShape(format!(
            "replay knot {k} has {} values, abstraction {} has {inputs} features",
            knot.len(),
            def.abstraction.name
        )));
    }
    Ok(())
}

fn check_classifier(
    what: &'static str,
    c: &Classifier,
    vars: usize,
    env: &str,
) -> Result<(), Rejection> {
    if c.inputs() != vars {
        return Err(Rejection::ClassifierInputs {
            what,
            got: c.inputs(),
            expected: vars,
            env: env.to_owned(),
        });
    }
    if let Some((i, p)) = c
        .positives
        .iter()
        .enumerate()
        .find(|(_, p)| p.len() != vars)
    {
        return Err(Rejection::ClassifierShape(format!(
            "{what} positive example {i} has {} values, env {env} has {vars} state variables",
            p.len()
        )));
    }
    if let Some(d) = c.max_distance
        && d < 0.0
    {
        return Err(Rejection::ClassifierShape(format!(
            "{what} max_distance {d} is negative"
        )));
    }
    if c.kind == ClassifierKind::Always {
        return Ok(());
    }
    let expected = c.num_features().ok_or_else(|| {
        Rejection::ClassifierShape(format!(
            "{what} of degree {} over {vars} inputs is too large",
            c.degree
        ))
    })?;
    if c.weights.len() != expected {
        return Err(Rejection::ClassifierShape(format!(
            "{what} has {} weights, degree {} over {vars} inputs needs {expected}",
            c.weights.len(),
            c.degree
        )));
    }
    Ok(())
}

fn check_finite(def: &SkillDef) -> Result<(), Rejection> {
    let non_finite = |what: String, value: f64| Rejection::NonFinite { what, value };
    let first_bad = |xs: &[f64]| xs.iter().position(|x| !x.is_finite());
    for (a, w) in def.policy.weights.iter().enumerate() {
        if let Some(i) = first_bad(w) {
            return Err(non_finite(format!("policy weight {i} of action {a}"), w[i]));
        }
    }
    for (k, knot) in def.replay.iter().flat_map(|r| r.knots.iter().enumerate()) {
        if let Some(i) = first_bad(knot) {
            return Err(non_finite(format!("replay knot {k} value {i}"), knot[i]));
        }
    }
    for (i, &(lo, hi)) in def.abstraction.bounds.iter().enumerate() {
        if !lo.is_finite() || !hi.is_finite() {
            let v = if lo.is_finite() { hi } else { lo };
            return Err(non_finite(format!("abstraction bound of feature {i}"), v));
        }
    }
    let mut classifiers = vec![("initiation classifier", &def.initiation)];
    if let Termination::Region(c) = &def.termination {
        classifiers.push(("termination region classifier", c));
    }
    for (what, c) in classifiers {
        if let Some(i) = first_bad(&c.weights) {
            return Err(non_finite(format!("{what} weight {i}"), c.weights[i]));
        }
        for (i, &(lo, hi)) in c.bounds.iter().enumerate() {
            if !lo.is_finite() || !hi.is_finite() {
                let v = if lo.is_finite() { hi } else { lo };
                return Err(non_finite(format!("{what} bound of input {i}"), v));
            }
        }
        for (j, p) in c.positives.iter().enumerate() {
            if let Some(i) = first_bad(p) {
                return Err(non_finite(format!("{what} positive {j} value {i}"), p[i]));
            }
        }
        if let Some(d) = c.max_distance
            && !d.is_finite()
        {
            return Err(non_finite(format!("{what} max_distance"), d));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synth::{pinball_spec, skill};

    fn kind(def: &SkillDef) -> &'static str {
        validate(def, &pinball_spec()).unwrap_err().kind()
    }

    #[test]
    fn a_well_formed_skill_passes() {
        validate(&skill("a", 1), &pinball_spec()).unwrap();
    }

    #[test]
    fn each_invalid_kind_is_named() {
        let mut s = skill("a", 1);
        s.policy.weights[1][3] = f64::NAN;
        assert_eq!(kind(&s), "non_finite");
        let msg = validate(&s, &pinball_spec()).unwrap_err().to_string();
        assert!(msg.contains("policy weight 3 of action 1"), "{msg}");

        let mut s = skill("a", 1);
        s.initiation.weights[0] = f64::INFINITY;
        assert_eq!(kind(&s), "non_finite");

        let mut s = skill("a", 1);
        s.policy.weights[2].pop();
        assert_eq!(kind(&s), "policy_shape");
        let msg = validate(&s, &pinball_spec()).unwrap_err().to_string();
        assert!(msg.contains("action 2") && msg.contains("has 16"), "{msg}");

        let mut s = skill("a", 1);
        s.policy.weights.pop();
        assert_eq!(kind(&s), "policy_shape");

        let mut s = skill("a", 1);
        s.initiation.weights.push(0.0);
        assert_eq!(kind(&s), "classifier_shape");

        let mut s = skill("a", 1);
        s.initiation.bounds.pop();
        assert_eq!(kind(&s), "classifier_inputs");

        let mut s = skill("a/b", 1);
        assert_eq!(kind(&s), "bad_name");
        s.id = "a".into();
        s.parent = Some("a".into());
        assert_eq!(kind(&s), "bad_name");

        let mut s = skill("a", 1);
        s.abstraction.features[0] = StateFeature::Var(9);
        assert_eq!(kind(&s), "abstraction");
    }

    #[test]
    fn replay_splines_are_checked() {
        let mut s = skill("a", 1);
        let n = s.abstraction.features.len();
        s.replay = Some(skillbus_bus::msg::SplinePolicy {
            knots: vec![vec![0.5; n], vec![0.25; n]],
        });
        validate(&s, &pinball_spec()).unwrap();
        s.replay = Some(skillbus_bus::msg::SplinePolicy {
            knots: vec![vec![0.5; n + 1]],
        });
        let msg = validate(&s, &pinball_spec()).unwrap_err().to_string();
        assert!(msg.contains("replay knot 0 has"), "{msg}");
        s.replay = Some(skillbus_bus::msg::SplinePolicy { knots: vec![] });
        assert_eq!(kind(&s), "policy_shape");
        s.replay = Some(skillbus_bus::msg::SplinePolicy {
            knots: vec![vec![f64::INFINITY; n]],
        });
        assert_eq!(kind(&s), "non_finite");
    }

    #[test]
    fn weights_may_follow_the_abstractions_actions() {
        let mut s = skill("a", 1);
        s.abstraction.actions = Some(vec![0, 1]);
        s.policy.weights.truncate(2);
        validate(&s, &pinball_spec()).unwrap();
        s.abstraction.actions = Some(vec![0, 7]);
        assert_eq!(kind(&s), "abstraction");
    }

    #[test]
    fn always_classifiers_need_no_weights() {
        let mut s = skill("a", 1);
        s.initiation = Classifier::always(vec![(0.0, 1.0); 4]);
        validate(&s, &pinball_spec()).unwrap();
    }
}
