//! Abstraction-selection messages (`abstraction/select`, seed ch. 4): a library and sample
//! trajectories in, whole or streamed in chunks under a session id; the ranking of the library
//! (BIC and posterior per abstraction), the choice and its initial value function out.

use serde::{Deserialize, Serialize};

use super::env::Trajectory;
use super::skill::{Abstraction, FourierSpec};

/// Where the abstraction library of a selection comes from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub enum LibrarySource {
    /// The abstractions themselves, in the order the reply ranks them.
    Inline(Vec<Abstraction>),
    /// The `abstractions` of the `EnvSpec` that environment `env` serves on `sim/{env}/spec`.
    Env(String),
}

/// The sample size n of the likelihood and the BIC penalty of a selection (seed Fig. 4.2 lines
/// 18–21, eq. 4.1, 4.5, 4.7): ll = −n/2 + (n/2) ln β, BIC = ll − ½ |Φ| ln n.
///
/// The default is `Kish`: with ρ < 1 the weighted error rests on the last ≈ 1/(1−ρ) samples of
/// each trajectory, and counting all m of them (`Samples`) lets the 360-parameter null
/// abstraction win on random-policy Playroom trajectories (docs/results/
/// abstraction-accuracy-absnull). All three are equal when every ρ = 1.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "kebab-case")]
pub enum SampleCount {
    /// The seed's literal reading: n = m, every sample, and β = m/e (a heteroscedastic
    /// Gaussian with variance (βρ̄_j)⁻¹ per sample).
    Samples,
    /// n = Σ_j ρ̄_j, the weights as fractions of a sample (a weighted likelihood), and
    /// β = Σ_j ρ̄_j / e, the precision of a sample of weight 1.
    WeightSum,
    /// n = (Σ_j ρ̄_j)² / Σ_j ρ̄_j², Kish's effective sample size of the weights, and
    /// β = Σ_j ρ̄_j / e as for `WeightSum`.
    #[default]
    Kish,
}

impl SampleCount {
    pub const ALL: [SampleCount; 3] = [
        SampleCount::Samples,
        SampleCount::WeightSum,
        SampleCount::Kish,
    ];

    /// `samples`, `weight-sum` or `kish` (as on the wire and on command lines).
    pub fn name(self) -> &'static str {
        match self {
            SampleCount::Samples => "samples",
            SampleCount::WeightSum => "weight-sum",
            SampleCount::Kish => "kish",
        }
    }
}

impl std::fmt::Display for SampleCount {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for SampleCount {
    type Err = String;

    fn from_str(s: &str) -> Result<SampleCount, String> {
        SampleCount::ALL
            .into_iter()
            .find(|c| c.name() == s)
            .ok_or_else(|| format!("unknown sample count {s:?} (samples, weight-sum or kish)"))
    }
}

/// Selector parameters. [`Default`] gives the seed's values (§4.2.2–4.3): ρ = 0.95,
/// η = 10⁻⁴, γ = 1, a 2nd-order selection basis, a uniform prior; and Kish's sample size.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct SelectionParams {
    /// ρ of every sample, in (0, 1].
    pub rho: f64,
    /// Ridge regularisation η of w = (A + ηI)⁻¹ b, ≥ 0.
    pub eta: f64,
    /// Discount γ of the Monte Carlo returns, in [0, 1].
    pub gamma: f64,
    /// Fit every abstraction with a Fourier basis of this order (keeping its kind); `None`:
    /// the order each abstraction declares.
    pub selection_order: Option<u32>,
    /// Prior weights by abstraction name (≥ 0; normalised by the service). Abstractions not
    /// listed weigh 1; an empty list is the uniform prior.
    pub prior: Vec<(String, f64)>,
    /// Seed of the draws of `StateFeature::Random` features.
    pub seed: u64,
    /// The sample size of the likelihood and the penalty; a message without it gets the
    /// default.
    #[serde(default)]
    pub sample_count: SampleCount,
}

impl Default for SelectionParams {
    fn default() -> Self {
        SelectionParams {
            rho: 0.95,
            eta: 1e-4,
            gamma: 1.0,
            selection_order: Some(2),
            prior: Vec::new(),
            seed: 0,
            sample_count: SampleCount::default(),
        }
    }
}

/// What a selection is over: the library, the shape of the environment, the parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct SelectionSetup {
    pub library: LibrarySource,
    /// Variables of a full state. `None`: from the env's spec, or else the first trajectory.
    pub state_dim: Option<u32>,
    /// Primitive actions. `None`: from the env's spec, or else one more than the largest
    /// action index in the library's action subsets and the first request's trajectories.
    pub num_actions: Option<u32>,
    pub params: SelectionParams,
}

/// A selection query on `abstraction/select`.
///
/// Without a session it is one-shot: `setup` is required and the reply ranks `trajectories`.
/// With a session id (chosen by the client, unique on the bus) the trajectories of every
/// request under that id accumulate: the first request opens the session and carries the
/// setup; later ones carry only trajectories (a setup there must equal the session's);
/// `finish` closes it after answering. A session idle for longer than the service's timeout
/// is dropped.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct SelectionRequest {
    pub session: Option<String>,
    pub setup: Option<SelectionSetup>,
    /// Whole trajectories in full-state coordinates (at least one, except in a `finish`).
    pub trajectories: Vec<Trajectory>,
    pub finish: bool,
}

/// One abstraction's fit (seed Fig. 4.2 lines 15–21) on the data of a reply.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct FitScore {
    /// BIC = ll − ½ |Φ| ln m (eq. 4.1).
    pub bic: f64,
    /// ll of Fig. 4.2 line 20 (eq. 4.5 without the terms common to every abstraction).
    pub log_likelihood: f64,
    /// Eq. 4.5 in full.
    pub log_likelihood_full: f64,
    /// The weighted squared error e used (eq. 4.9), floored at its rounding bound.
    pub error: f64,
    /// e as computed, its rounding bound, and whether it was floored.
    pub error_raw: f64,
    pub error_tolerance: f64,
    pub floored: bool,
    /// ln β = ln N − ln e (N = m or Σ ρ̄, see [`SampleCount`]).
    pub ln_beta: f64,
    /// |Φ|, the parameter count of the BIC.
    pub parameters: u64,
    /// n of the likelihood and the penalty (see [`SampleCount`]); absent from older replies,
    /// which used n = m.
    #[serde(default)]
    pub effective_samples: Option<f64>,
}

/// One abstraction's line of a ranking.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct AbstractionScore {
    pub name: String,
    /// Basis functions of its selection basis.
    pub features: u64,
    /// The fit, or why the abstraction could not be fitted (its posterior is then 0).
    pub fit: Result<FitScore, String>,
    /// ln P(M | D) and P(M | D).
    pub log_posterior: f64,
    pub posterior: f64,
}

/// The chosen abstraction's fitted value function V(s) = w·φ(σ(s)) over its selection basis.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct InitialWeights {
    pub abstraction: String,
    pub fourier: FourierSpec,
    /// Abstract features (the basis inputs).
    pub inputs: u64,
    pub weights: Vec<f64>,
}

/// The answer to a [`SelectionRequest`]: every abstraction in library order, the choice, its
/// confidence and initial weights, and how much data they rest on.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct SelectionReply {
    /// Instance name of the service that answered (and holds the session).
    pub service: String,
    pub session: Option<String>,
    /// The session stays open for more trajectories (false for one-shot and `finish`).
    pub open: bool,
    pub scores: Vec<AbstractionScore>,
    /// Library index of the choice (the highest posterior).
    pub chosen: u64,
    /// Its posterior.
    pub confidence: f64,
    pub initial: InitialWeights,
    /// Finished trajectories and samples the fits used.
    pub trajectories: u64,
    pub samples: u64,
}

impl SelectionReply {
    /// The chosen abstraction's line, if `chosen` is in range.
    pub fn chosen_score(&self) -> Option<&AbstractionScore> {
        usize::try_from(self.chosen)
            .ok()
            .and_then(|i| self.scores.get(i))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::codec::{decode, encode};
    use crate::msg::{Action, FourierKind, Message, StateFeature};

    fn request() -> SelectionRequest {
        SelectionRequest {
            session: Some("zid-3".into()),
            setup: Some(SelectionSetup {
                library: LibrarySource::Inline(vec![Abstraction {
                    name: "x".into(),
                    features: vec![StateFeature::Diff(0, 1)],
                    bounds: vec![(-1.0, 1.0)],
                    actions: Some(vec![0, 2]),
                    fourier: FourierSpec {
                        order: 3,
                        kind: FourierKind::Full,
                    },
                }]),
                state_dim: Some(2),
                num_actions: None,
                params: SelectionParams {
                    prior: vec![("x".into(), 2.5)],
                    ..SelectionParams::default()
                },
            }),
            trajectories: vec![Trajectory {
                id: "t0".into(),
                source: "test".into(),
                env: "e".into(),
                states: vec![vec![0.0, 1.0], vec![0.5, 0.25]],
                actions: vec![Action::Discrete(2)],
                rewards: vec![-1.0],
                terminal: true,
                modes: vec![],
            }],
            finish: false,
        }
    }

    fn reply() -> SelectionReply {
        let fit = FitScore {
            bic: -12.5,
            log_likelihood: -3.0,
            log_likelihood_full: -7.25,
            error: 0.125,
            error_raw: 0.125,
            error_tolerance: 1e-12,
            floored: false,
            ln_beta: 2.0,
            parameters: 16,
            effective_samples: Some(19.5),
        };
        SelectionReply {
            service: "svc".into(),
            session: None,
            open: false,
            scores: vec![
                AbstractionScore {
                    name: "x".into(),
                    features: 16,
                    fit: Ok(fit),
                    log_posterior: 0.0,
                    posterior: 1.0,
                },
                AbstractionScore {
                    name: "y".into(),
                    features: 4,
                    fit: Err("A + 0·I is singular".into()),
                    log_posterior: f64::NEG_INFINITY,
                    posterior: 0.0,
                },
            ],
            chosen: 0,
            confidence: 1.0,
            initial: InitialWeights {
                abstraction: "x".into(),
                fourier: FourierSpec {
                    order: 2,
                    kind: FourierKind::Full,
                },
                inputs: 1,
                weights: vec![0.1, -0.2, 0.3],
            },
            trajectories: 1,
            samples: 1,
        }
    }

    #[test]
    fn selection_messages_round_trip_with_their_schemas() {
        let req = request();
        let back: SelectionRequest =
            decode(Some(&SelectionRequest::schema_id()), &encode(&req).unwrap()).unwrap();
        assert_eq!(back, req);
        let env = SelectionRequest {
            setup: Some(SelectionSetup {
                library: LibrarySource::Env("playroom".into()),
                state_dim: None,
                num_actions: None,
                params: SelectionParams::default(),
            }),
            ..req.clone()
        };
        let back: SelectionRequest =
            decode(Some(&SelectionRequest::schema_id()), &encode(&env).unwrap()).unwrap();
        assert_eq!(back, env);
        let rep = reply();
        let back: SelectionReply =
            decode(Some(&SelectionReply::schema_id()), &encode(&rep).unwrap()).unwrap();
        assert_eq!(back, rep);
        assert_eq!(back.scores[1].log_posterior, f64::NEG_INFINITY);
        assert_eq!(back.chosen_score().map(|s| s.name.as_str()), Some("x"));
    }

    #[test]
    fn selection_schemas_are_named_and_checked() {
        assert_eq!(
            SelectionRequest::schema_id(),
            "skillbus.SelectionRequest/v1"
        );
        assert_eq!(SelectionReply::schema_id(), "skillbus.SelectionReply/v1");
        let bytes = encode(&request()).unwrap();
        let err = decode::<SelectionReply>(Some(&SelectionRequest::schema_id()), &bytes)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("SelectionRequest") && err.contains("SelectionReply"),
            "{err}"
        );
        // A reply is not a request, whatever the label says.
        assert!(
            decode::<SelectionRequest>(
                Some(&SelectionRequest::schema_id()),
                &encode(&reply()).unwrap()
            )
            .is_err()
        );
    }

    #[test]
    fn params_without_a_sample_count_still_parse() {
        // SelectionParams as it was before `sample_count`.
        #[derive(Serialize, schemars::JsonSchema)]
        struct OldParams {
            rho: f64,
            eta: f64,
            gamma: f64,
            selection_order: Option<u32>,
            prior: Vec<(String, f64)>,
            seed: u64,
        }
        let old = OldParams {
            rho: 0.9,
            eta: 1e-3,
            gamma: 1.0,
            selection_order: None,
            prior: vec![("x".into(), 2.0)],
            seed: 7,
        };
        let mut bytes = Vec::new();
        ciborium::into_writer(&old, &mut bytes).unwrap();
        let p: SelectionParams = ciborium::from_reader(bytes.as_slice()).unwrap();
        assert_eq!((p.rho, p.eta, p.seed), (0.9, 1e-3, 7));
        assert_eq!(p.sample_count, SampleCount::Kish);
    }

    #[test]
    fn sample_counts_have_names_that_parse_back() {
        for c in SampleCount::ALL {
            assert_eq!(c.name().parse::<SampleCount>(), Ok(c));
            assert_eq!(c.to_string(), c.name());
        }
        assert!("m".parse::<SampleCount>().unwrap_err().contains("kish"));
        let p = SelectionParams {
            sample_count: SampleCount::Kish,
            ..SelectionParams::default()
        };
        let mut bytes = Vec::new();
        ciborium::into_writer(&p, &mut bytes).unwrap();
        let back: SelectionParams = ciborium::from_reader(bytes.as_slice()).unwrap();
        assert_eq!(back, p);
    }

    #[test]
    fn the_defaults_are_the_seeds() {
        let p = SelectionParams::default();
        assert_eq!((p.rho, p.eta, p.gamma), (0.95, 1e-4, 1.0));
        assert_eq!(p.selection_order, Some(2));
        assert!(p.prior.is_empty());
    }
}
