//! CST messages (`cst/segment`, seed ch. 5): demonstration trajectories, the model library and
//! the segmenter/merge parameters in; the segments of each trajectory and the merged skill tree
//! (one `SkillDef` per node, linked by `parent`) out.

use serde::{Deserialize, Serialize};

use super::env::Trajectory;
use super::skill::{Abstraction, FourierKind, FourierSpec, SkillTree};

/// Where the models of a segmentation (the abstraction library, seed §5.2.1) come from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub enum ModelLibrary {
    /// The abstractions themselves.
    Inline(Vec<Abstraction>),
    /// The `abstractions` of the `EnvSpec` environment `env` serves on `sim/{env}/spec`.
    Env(String),
}

/// How the seed's footnote 2 parameters (expected noise variance σ_v², sharpness β_v) become
/// the prior σ² ~ InvGamma(v/2, u/2) of the segment model (docs/decisions/cst-noise-prior.md).
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "lowercase")]
pub enum NoisePriorReading {
    /// Mode σ_v², shape v = β_v/σ_v², u = (v + 2)σ_v²: proper for every β_v > 0, flatter as
    /// β_v → 0, the footnote's own prior when β_v ≫ σ_v².
    #[default]
    Mode,
    /// The footnote as printed: u = σ_v² + β_v, v = β_v/σ_v² − 1 (improper for β_v < σ_v²,
    /// which rewards one-step segments).
    Literal,
}

/// `mode` or `literal`.
impl std::str::FromStr for NoisePriorReading {
    type Err = String;

    fn from_str(s: &str) -> Result<NoisePriorReading, String> {
        match s {
            "mode" => Ok(NoisePriorReading::Mode),
            "literal" => Ok(NoisePriorReading::Literal),
            _ => Err(format!("`{s}`: expected `mode` or `literal`")),
        }
    }
}

/// Segmenter and merge parameters. [`Default`] gives the seed's Pinball values (§5.3): k = 100,
/// N = 50 and M = 30 (the seed's "N = 30, M = 50" swapped: M < N), a full 1st-order Fourier
/// basis for segmentation and a full 3rd-order one for merging, σ_v² = 15², β_v = 10⁻⁴,
/// δ = 100 (the seed's δ = 10⁻⁴ read as the prior precision, DESIGN §5), alignment Gaussians of
/// variance 0.5², γ = 1, the noise prior in its default (mode) reading. A field left out when
/// decoding (a JSON parameters file, say) takes its default.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default)]
pub struct SegmentParams {
    /// Order of the segmentation basis (its kind is `merge`'s, or the abstraction's).
    pub segment_order: u32,
    /// The merge basis, which is also the basis of the skills' value functions and policies;
    /// `None`: each abstraction's own.
    pub merge: Option<FourierSpec>,
    /// k, the expected segment length in steps.
    pub expected_length: f64,
    /// N: resample when this many particles exist; M: how many are kept (M < N).
    pub max_particles: u32,
    pub kept_particles: u32,
    /// Noise prior of segmentation: σ_v², β_v, δ.
    pub noise_variance: f64,
    pub noise_scale: f64,
    pub weight_scale: f64,
    /// How σ_v² and β_v become the inverse-gamma prior on σ² (of segmentation and merging).
    pub noise_prior: NoisePriorReading,
    /// Noise prior of merging (and of the value fits); `None`: the segmentation prior.
    pub merge_prior: Option<(f64, f64, f64)>,
    /// Discount of the returns to the end of each trajectory (eq. 5.5), in [0, 1].
    pub gamma: f64,
    /// Variance of the alignment Gaussians at earlier changepoints (seed §5.2.2); `None`: no
    /// alignment bias.
    pub alignment_variance: Option<f64>,
    /// Merge only segments whose σ(x) boxes intersect.
    pub require_overlap: bool,
    /// Seed of the resampling draws.
    pub seed: u64,
    /// Motor modalities (seed §5.4): steps whose trajectory `modes` entry is `mode` may only
    /// start segments over the abstractions whose names begin with `prefix`. Whenever a
    /// trajectory's mode changes, a changepoint is forced (with or without an entry here).
    pub modalities: Vec<Modality>,
}

/// Which abstractions a motor modality's segments may use.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Modality {
    pub mode: String,
    /// An abstraction-name prefix, e.g. `torso-` for the wheels.
    pub prefix: String,
}

impl Default for SegmentParams {
    fn default() -> Self {
        SegmentParams {
            segment_order: 1,
            merge: Some(FourierSpec {
                order: 3,
                kind: FourierKind::Full,
            }),
            expected_length: 100.0,
            max_particles: 50,
            kept_particles: 30,
            noise_variance: 225.0,
            noise_scale: 1e-4,
            weight_scale: 100.0,
            noise_prior: NoisePriorReading::Mode,
            merge_prior: None,
            gamma: 1.0,
            alignment_variance: Some(0.25),
            require_overlap: true,
            seed: 0,
            modalities: vec![],
        }
    }
}

/// A segmentation query on `cst/segment`: segment every trajectory (in order, each biased
/// towards the changepoints of the earlier ones) and merge the chains into one skill tree.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct SegmentRequest {
    /// Environment the skills are for (their `env`); an `Env` library must name the same one.
    pub env: String,
    pub library: ModelLibrary,
    /// Whole trajectories in full-state coordinates (at least one).
    pub trajectories: Vec<Trajectory>,
    pub params: SegmentParams,
    /// Skill ids are `{prefix}-n{node}`; `None`: the service picks a unique prefix.
    pub id_prefix: Option<String>,
}

/// One segment of a trajectory: steps `start..end`, its model, the skill it became.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct SegmentInfo {
    pub start: u64,
    pub end: u64,
    /// Name of the abstraction whose model generated it.
    pub model: String,
    /// Id of the skill (tree node) it was merged into.
    pub skill: String,
}

/// The segmentation of one trajectory, first segment first.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct TrajectorySegments {
    pub trajectory: String,
    pub segments: Vec<SegmentInfo>,
}

/// The answer to a [`SegmentRequest`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct SegmentReply {
    /// The service that answered.
    pub service: String,
    pub segments: Vec<TrajectorySegments>,
    /// One skill per tree node, parents linked by id (roots first is not guaranteed).
    pub tree: SkillTree,
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn params_leave_out_what_is_default_and_name_the_prior_reading() {
        let p: SegmentParams =
            serde_json::from_str(r#"{"noise_variance": 25.0, "noise_prior": "literal"}"#).unwrap();
        assert_eq!(p.noise_variance, 25.0);
        assert_eq!(p.noise_prior, NoisePriorReading::Literal);
        assert_eq!(p.expected_length, SegmentParams::default().expected_length);
        let d: SegmentParams = serde_json::from_str("{}").unwrap();
        assert_eq!(d, SegmentParams::default());
        assert_eq!(d.noise_prior, NoisePriorReading::Mode);
        let e = serde_json::from_str::<SegmentParams>("{\n\"noise_prior\": \"flat\"}").unwrap_err();
        assert!(e.to_string().contains("flat") && e.line() == 2, "{e}");
    }

    #[test]
    fn prior_readings_parse_by_name() {
        assert_eq!("mode".parse(), Ok(NoisePriorReading::Mode));
        assert_eq!("literal".parse(), Ok(NoisePriorReading::Literal));
        let e = "flat".parse::<NoisePriorReading>().unwrap_err();
        assert_eq!(e, "`flat`: expected `mode` or `literal`");
    }
}
