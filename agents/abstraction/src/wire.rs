//! Between the selection core and the `abstraction/select` messages of `skillbus_wire::msg`:
//! a setup becomes a [`Selector`], a [`Selection`] becomes a reply, and a reply becomes a
//! [`Selection`] again. Pure conversions; the service and its clients do the I/O.

use skillbus_wire::msg::{Abstraction, SelectionSetup};
use skillbus_wire::msg::{
    AbstractionScore, Action, ActionSpace, EnvSpec, FitScore, InitialWeights, SelectionParams,
    SelectionReply, Trajectory,
};

use crate::config::SelectorConfig;
use crate::error::SelectError;
use crate::fit::Fit;
use crate::initial::InitialValue;
use crate::posterior::Prior;
use crate::ranking::{RankEntry, Ranking, Selection};
use crate::selector::Selector;

/// The selector configuration of `params`.
pub fn config_of(params: &SelectionParams) -> SelectorConfig {
    SelectorConfig {
        gamma: params.gamma,
        rho: params.rho,
        eta: params.eta,
        selection_order: params.selection_order,
        seed: params.seed,
        sample_count: params.sample_count,
    }
}

/// The prior of `params` over a library with these names (library order): listed names get
/// their weight, the others 1; an empty list is uniform.
///
/// # Errors
/// A name that is not in the library, or that is listed twice.
pub fn prior_of(params: &SelectionParams, names: &[&str]) -> Result<Prior, SelectError> {
    if params.prior.is_empty() {
        return Ok(Prior::Uniform);
    }
    let mut weights = vec![1.0; names.len()];
    for (k, (name, w)) in params.prior.iter().enumerate() {
        if params.prior[..k].iter().any(|(n, _)| n == name) {
            return Err(SelectError::Prior(format!(
                "abstraction {name:?} appears twice in the prior"
            )));
        }
        let i = names.iter().position(|n| n == name).ok_or_else(|| {
            SelectError::UnknownAbstraction {
                name: name.clone(),
                known: names.iter().map(|s| (*s).to_owned()).collect(),
            }
        })?;
        weights[i] = *w;
    }
    Ok(Prior::Weights(weights))
}

/// State variables and primitive actions of a selection: what `setup` says, else what the
/// env's `spec` declares, else the first trajectory's state length and one more than the
/// largest action index of the library and the trajectories.
///
/// # Errors
/// [`SelectError::EmptyData`] when the state dimension cannot be told (no spec, no
/// trajectory).
pub fn shape_of(
    setup: &SelectionSetup,
    spec: Option<&EnvSpec>,
    library: &[Abstraction],
    trajectories: &[Trajectory],
) -> Result<(usize, usize), SelectError> {
    let state_dim = match (setup.state_dim, spec) {
        (Some(n), _) => n as usize,
        (None, Some(spec)) => spec.variables.len(),
        (None, None) => trajectories
            .first()
            .and_then(|t| t.states.first())
            .map(Vec::len)
            .ok_or(SelectError::EmptyData(
                "no trajectory to tell the state dimension from (give state_dim)",
            ))?,
    };
    let num_actions = match (setup.num_actions, spec.map(|s| &s.actions)) {
        (Some(n), _) => n as usize,
        (None, Some(ActionSpace::Discrete { names })) => names.len(),
        (None, Some(ActionSpace::Continuous { .. })) => 0,
        (None, None) => {
            let in_library = library
                .iter()
                .flat_map(|a| a.actions.iter().flatten().copied());
            let in_data = trajectories
                .iter()
                .flat_map(|t| &t.actions)
                .filter_map(|a| match a {
                    Action::Discrete(i) => Some(*i),
                    Action::Continuous(_) => None,
                });
            in_library
                .chain(in_data)
                .max()
                .map_or(0, |m| m as usize + 1)
        }
    };
    Ok((state_dim, num_actions))
}

/// A fresh selector for `setup` over `library`.
///
/// # Errors
/// As [`Selector::new`] and [`prior_of`].
pub fn selector_of(
    setup: &SelectionSetup,
    library: &[Abstraction],
    state_dim: usize,
    num_actions: usize,
) -> Result<Selector, SelectError> {
    let sel = Selector::new(library, state_dim, num_actions, config_of(&setup.params))?;
    let prior = prior_of(&setup.params, &sel.names())?;
    sel.with_prior(prior)
}

fn score_of(entry: &RankEntry) -> AbstractionScore {
    AbstractionScore {
        name: entry.name.clone(),
        features: entry.features as u64,
        fit: match &entry.fit {
            Ok(f) => Ok(FitScore {
                bic: f.bic,
                log_likelihood: f.log_likelihood,
                log_likelihood_full: f.log_likelihood_full,
                error: f.error,
                error_raw: f.error_raw,
                error_tolerance: f.error_tolerance,
                floored: f.floored,
                ln_beta: f.ln_beta,
                parameters: f.parameters as u64,
                effective_samples: Some(f.effective_samples),
            }),
            Err(e) => Err(e.to_string()),
        },
        log_posterior: entry.log_posterior,
        posterior: entry.posterior,
    }
}

/// The reply carrying `selection`, answered by `service`. Only the chosen abstraction's
/// weights travel (as `initial`); the other fits are sent without theirs.
pub fn reply_of(
    selection: &Selection,
    service: &str,
    session: Option<String>,
    open: bool,
) -> SelectionReply {
    let r = &selection.ranking;
    let v = &selection.initial;
    SelectionReply {
        service: service.to_owned(),
        session,
        open,
        scores: r.entries.iter().map(score_of).collect(),
        chosen: selection.chosen as u64,
        confidence: selection.confidence,
        initial: InitialWeights {
            abstraction: v.abstraction.clone(),
            fourier: v.fourier,
            inputs: v.inputs as u64,
            weights: v.weights.clone(),
        },
        trajectories: r.trajectories,
        samples: r.samples,
    }
}

/// The selection a reply describes. Every fit but the chosen one has no weights (they are not
/// sent); an abstraction that could not be fitted has its reason as [`SelectError::Reported`].
///
/// # Errors
/// [`SelectError::Reported`] for a reply that does not hold together (a choice out of range,
/// initial weights of another abstraction).
pub fn selection_of(reply: &SelectionReply) -> Result<Selection, SelectError> {
    let bad = |why: String| SelectError::Reported(format!("malformed selection reply: {why}"));
    let chosen = usize::try_from(reply.chosen)
        .ok()
        .filter(|&i| i < reply.scores.len())
        .ok_or_else(|| {
            bad(format!(
                "choice {} of {} abstractions",
                reply.chosen,
                reply.scores.len()
            ))
        })?;
    let initial = &reply.initial;
    if initial.abstraction != reply.scores[chosen].name {
        return Err(bad(format!(
            "initial weights of {:?} for the choice {:?}",
            initial.abstraction, reply.scores[chosen].name
        )));
    }
    let entries = reply
        .scores
        .iter()
        .enumerate()
        .map(|(i, s)| RankEntry {
            name: s.name.clone(),
            features: s.features as usize,
            fit: match &s.fit {
                Ok(f) => Ok(Fit {
                    weights: if i == chosen {
                        initial.weights.clone()
                    } else {
                        Vec::new()
                    },
                    error: f.error,
                    error_raw: f.error_raw,
                    error_tolerance: f.error_tolerance,
                    floored: f.floored,
                    ln_beta: f.ln_beta,
                    log_likelihood: f.log_likelihood,
                    log_likelihood_full: f.log_likelihood_full,
                    bic: f.bic,
                    samples: reply.samples,
                    effective_samples: f.effective_samples.unwrap_or(reply.samples as f64),
                    parameters: f.parameters as usize,
                }),
                Err(e) => Err(SelectError::Reported(e.clone())),
            },
            log_posterior: s.log_posterior,
            posterior: s.posterior,
        })
        .collect();
    let ranking = Ranking::from_parts(entries, reply.samples, reply.trajectories, chosen)
        .ok_or_else(|| bad("choice out of range".to_owned()))?;
    Ok(Selection {
        ranking,
        chosen,
        confidence: reply.confidence,
        initial: InitialValue {
            abstraction: initial.abstraction.clone(),
            fourier: initial.fourier,
            inputs: initial.inputs as usize,
            weights: initial.weights.clone(),
        },
    })
}

/// `selection` as [`selection_of`] rebuilds it from its reply: the fits of the abstractions
/// not chosen lose their weights (and unfitted reasons become [`SelectError::Reported`]).
pub fn as_sent(selection: &Selection) -> Selection {
    let mut s = selection.clone();
    for (i, e) in s.ranking.entries.iter_mut().enumerate() {
        match &mut e.fit {
            Ok(f) if i != selection.chosen => f.weights.clear(),
            Ok(_) => {}
            Err(err) => e.fit = Err(SelectError::Reported(err.to_string())),
        }
    }
    s
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use skillbus_wire::msg::{FourierKind, FourierSpec, LibrarySource, StateFeature};

    fn lib() -> Vec<Abstraction> {
        let spec = FourierSpec {
            order: 2,
            kind: FourierKind::Full,
        };
        let mk = |name: &str, f: StateFeature| Abstraction {
            name: name.into(),
            features: vec![f],
            bounds: vec![(0.0, 1.0)],
            actions: None,
            fourier: spec,
        };
        vec![
            mk("x0", StateFeature::Var(0)),
            mk("x1", StateFeature::Var(1)),
            mk("r", StateFeature::Random),
        ]
    }

    fn traj(i: usize) -> Trajectory {
        let states: Vec<Vec<f64>> = (0..=6)
            .map(|k| {
                vec![
                    (k as f64 * 0.13 + i as f64 * 0.07) % 1.0,
                    1.0 - k as f64 / 6.0,
                ]
            })
            .collect();
        Trajectory {
            id: format!("t{i}"),
            source: "test".into(),
            env: "e".into(),
            actions: vec![Action::Discrete(1); 6],
            rewards: (0..6).map(|k| if k == 5 { 10.0 } else { -1.0 }).collect(),
            states,
            terminal: true,
            modes: vec![],
        }
    }

    fn setup() -> SelectionSetup {
        SelectionSetup {
            library: LibrarySource::Inline(lib()),
            state_dim: None,
            num_actions: None,
            params: SelectionParams::default(),
        }
    }

    #[test]
    fn the_wire_defaults_are_the_cores_with_the_seeds_selection_order() {
        let c = config_of(&SelectionParams::default());
        let d = SelectorConfig::default();
        assert_eq!(
            (c.rho, c.eta, c.gamma, c.seed),
            (d.rho, d.eta, d.gamma, d.seed)
        );
        assert_eq!(c.selection_order, Some(2));
    }

    #[test]
    fn priors_by_name_default_to_one_and_refuse_unknown_or_repeated_names() {
        let names = ["a", "b", "c"];
        let mut p = SelectionParams::default();
        assert_eq!(prior_of(&p, &names).unwrap(), Prior::Uniform);
        p.prior = vec![("c".into(), 0.0), ("a".into(), 3.0)];
        assert_eq!(
            prior_of(&p, &names).unwrap(),
            Prior::Weights(vec![3.0, 1.0, 0.0])
        );
        p.prior = vec![("d".into(), 1.0)];
        let e = prior_of(&p, &names).unwrap_err().to_string();
        assert!(e.contains("unknown abstraction \"d\""), "{e}");
        p.prior = vec![("a".into(), 1.0), ("a".into(), 2.0)];
        assert!(
            prior_of(&p, &names)
                .unwrap_err()
                .to_string()
                .contains("twice")
        );
    }

    #[test]
    fn shapes_come_from_the_setup_the_spec_or_the_data() {
        let t = [traj(0)];
        assert_eq!(shape_of(&setup(), None, &lib(), &t).unwrap(), (2, 2));
        let mut s = setup();
        s.state_dim = Some(5);
        s.num_actions = Some(9);
        assert_eq!(shape_of(&s, None, &lib(), &t).unwrap(), (5, 9));
        let spec = EnvSpec {
            envs: 1,
            kind: "k".into(),
            variables: vec![],
            actions: ActionSpace::Discrete {
                names: vec!["a".into(); 13],
            },
            abstractions: vec![],
            geometry: None,
            max_steps: None,
            dt: None,
        };
        assert_eq!(
            shape_of(&setup(), Some(&spec), &lib(), &t).unwrap(),
            (0, 13)
        );
        assert!(matches!(
            shape_of(&setup(), None, &lib(), &[]),
            Err(SelectError::EmptyData(_))
        ));
    }

    #[test]
    fn a_reply_gives_back_the_selection_as_sent() {
        let mut sel = selector_of(&setup(), &lib(), 2, 2).unwrap();
        for i in 0..4 {
            sel.observe_trajectory(&traj(i)).unwrap();
        }
        let s = sel.select().unwrap();
        let reply = reply_of(&s, "svc", Some("id".into()), true);
        assert_eq!(reply.scores.len(), 3);
        assert_eq!(reply.chosen_score().unwrap().name, s.name());
        let back = selection_of(&reply).unwrap();
        assert_eq!(back, as_sent(&s));
        assert_eq!(back.initial, s.initial);
        assert_eq!(back.ranking.confidence(), s.ranking.confidence());
        let mut wrong = reply.clone();
        wrong.chosen = 7;
        assert!(selection_of(&wrong).is_err());
        let mut wrong = reply;
        wrong.initial.abstraction = "elsewhere".into();
        assert!(selection_of(&wrong).is_err());
    }
}
