//! Segmenting and merging the Pinball demonstration pairs (seed §5.3.1): one model over the
//! full state (1st-order Fourier basis for segmentation, 3rd-order for merging), the first
//! trajectory of a pair segmented plainly, the second with the alignment bias at the first's
//! changepoints, both merged into one skill tree per pair.

use super::Result;
use crate::Context;
use skillbus_cst::{
    AlignmentBias, MergeConfig, Model, NoisePrior, Segment, Segmenter, SegmenterConfig, SkillTree,
    StepControl,
};
use skillbus_learn::AbstractionMap;
use skillbus_wire::msg::{
    Abstraction, ActionSpace, EnvSpec, FourierKind, FourierSpec, NoisePriorReading, StateFeature,
    Trajectory,
};

/// Regression targets of the segmenter.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Targets {
    /// Exact returns to the end of each demonstration (eq. 5.5), γ = 0 regression.
    Returns,
    /// Fig. 5.4's online traces (returns stop at each candidate segment's end).
    Traces,
}

impl std::str::FromStr for Targets {
    type Err = String;

    /// `returns` or `traces`.
    fn from_str(s: &str) -> std::result::Result<Targets, String> {
        match s {
            "returns" => Ok(Targets::Returns),
            "traces" => Ok(Targets::Traces),
            _ => Err(format!("`{s}`: expected `returns` or `traces`")),
        }
    }
}

/// The seed's §5.3.1 settings.
#[derive(Debug, Clone)]
pub struct SegmentSettings {
    pub targets: Targets,
    /// γ of the returns (the task's discount).
    pub gamma: f64,
    /// k, the expected skill length.
    pub expected_length: f64,
    pub sigma_v2: f64,
    pub beta_v: f64,
    /// δ in our convention (the seed's 10⁻⁴ is D's diagonal: δ = 100).
    pub delta: f64,
    pub max_particles: usize,
    pub kept_particles: usize,
    /// Variance of the alignment bias's isotropic Gaussians; `None`: no bias.
    pub alignment_variance: Option<f64>,
    /// How σ_v² and β_v become the inverse-gamma prior.
    pub noise_prior: NoisePriorReading,
    pub seed: u64,
}

impl Default for SegmentSettings {
    fn default() -> SegmentSettings {
        SegmentSettings {
            targets: Targets::Returns,
            gamma: 1.0,
            expected_length: 100.0,
            sigma_v2: 15.0 * 15.0,
            beta_v: 1e-4,
            delta: 100.0,
            max_particles: 50,
            kept_particles: 30,
            alignment_variance: Some(0.5 * 0.5),
            noise_prior: NoisePriorReading::Mode,
            seed: 0,
        }
    }
}

/// One demonstration pair, segmented and merged.
#[derive(Debug, Clone)]
pub struct PairTree {
    /// The segments of each trajectory, first segment first.
    pub chains: [Vec<Segment>; 2],
    /// The tree node of every segment of each chain.
    pub nodes: [Vec<usize>; 2],
    pub tree: SkillTree,
}

/// The model over the full state: segmentation order 1, merge order 3, full Fourier bases
/// over the environment's variable bounds.
fn state_model(spec: &EnvSpec) -> Result<Model> {
    let abs = Abstraction {
        name: "state".into(),
        features: (0..spec.variables.len() as u32)
            .map(StateFeature::Var)
            .collect(),
        bounds: spec.variables.iter().map(|v| (v.low, v.high)).collect(),
        actions: None,
        fourier: FourierSpec {
            order: 3,
            kind: FourierKind::Full,
        },
    };
    let num_actions = match &spec.actions {
        ActionSpace::Discrete { names } => names.len(),
        ActionSpace::Continuous { .. } => 1,
    };
    let map = AbstractionMap::new(&abs, spec.variables.len(), num_actions)?;
    Ok(Model::from_abstraction(map, 1)?)
}

fn noise_prior(s: &SegmentSettings) -> Result<NoisePrior> {
    Ok(NoisePrior::read(
        s.noise_prior,
        s.sigma_v2,
        s.beta_v,
        s.delta,
    )?)
}

fn segmenter(spec: &EnvSpec, s: &SegmentSettings) -> Result<Segmenter> {
    let config = SegmenterConfig {
        gamma: match s.targets {
            Targets::Returns => 0.0,
            Targets::Traces => s.gamma,
        },
        expected_length: s.expected_length,
        prior: noise_prior(s)?,
        max_particles: s.max_particles,
        kept_particles: s.kept_particles,
        seed: s.seed,
    };
    Ok(Segmenter::new(vec![state_model(spec)?], config)?)
}

/// Segments one trajectory, with `bias` added at every step's changepoint when given.
fn segment(
    spec: &EnvSpec,
    s: &SegmentSettings,
    tr: &Trajectory,
    bias: Option<&AlignmentBias>,
) -> Result<Vec<Segment>> {
    tr.validate()
        .with_context(|| format!("trajectory {}", tr.id))?;
    let mut seg = segmenter(spec, s)?;
    let targets = match s.targets {
        Targets::Returns => skillbus_cst::returns::returns(&tr.rewards, s.gamma),
        Targets::Traces => tr.rewards.clone(),
    };
    for (state, &y) in tr.states.iter().zip(&targets) {
        let control = StepControl {
            changepoint_log_bias: bias.map_or(0.0, |b| b.log_density(state)),
            ..StepControl::default()
        };
        seg.step_with(state, y, &control)?;
    }
    Ok(seg.segments())
}

/// Segments a pair (the second with the alignment bias at the first's changepoints) and
/// merges both chains into a tree (merge prior: the segmentation's).
pub fn segment_pair(
    spec: &EnvSpec,
    s: &SegmentSettings,
    pair: [&Trajectory; 2],
) -> Result<PairTree> {
    let first = segment(spec, s, pair[0], None)?;
    let second = match s.alignment_variance {
        Some(variance) if first.len() > 1 => {
            let bias = AlignmentBias::from_segments(&first, variance)?;
            segment(spec, s, pair[1], Some(&bias))?
        }
        _ => segment(spec, s, pair[1], None)?,
    };
    let mut tree = SkillTree::new(MergeConfig {
        prior: noise_prior(s)?,
        require_overlap: true,
    });
    let a = tree.add_chain(&first)?;
    let b = tree.add_chain(&second)?;
    Ok(PairTree {
        chains: [first, second],
        nodes: [a, b],
        tree,
    })
}

/// The rows of `segments-K.csv` (columns: [`SEGMENTS_COLUMNS`](crate::format::SEGMENTS_COLUMNS)):
/// pair `k`'s segments, chain by chain, each with its start state.
pub fn segment_rows(k: usize, pair: [&Trajectory; 2], t: &PairTree) -> Vec<Vec<String>> {
    let mut rows = Vec::new();
    for (c, (chain, nodes)) in t.chains.iter().zip(&t.nodes).enumerate() {
        for (i, (s, n)) in chain.iter().zip(nodes).enumerate() {
            let mut row = vec![
                k.to_string(),
                c.to_string(),
                pair[c].id.clone(),
                i.to_string(),
                s.start.to_string(),
                s.end.to_string(),
                s.len().to_string(),
                s.model.to_string(),
                n.to_string(),
            ];
            row.extend(s.start_state.iter().map(f64::to_string));
            rows.push(row);
        }
    }
    rows
}

/// The rows of `tree-K.csv` (columns: [`TREE_COLUMNS`](crate::format::TREE_COLUMNS)): one per
/// node of the merged tree.
pub fn tree_rows(t: &PairTree) -> Vec<Vec<String>> {
    t.tree
        .nodes()
        .iter()
        .enumerate()
        .map(|(i, n)| {
            let steps: usize = n
                .members
                .iter()
                .filter_map(|&(c, s)| t.chains.get(c)?.get(s).map(Segment::len))
                .sum();
            let members: Vec<String> = n.members.iter().map(|(c, s)| format!("{c}:{s}")).collect();
            vec![
                i.to_string(),
                n.parent.map_or_else(String::new, |p| p.to_string()),
                n.model.to_string(),
                n.members.len().to_string(),
                steps.to_string(),
                members.join(" "),
            ]
        })
        .collect()
}
