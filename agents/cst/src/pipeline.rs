//! From demonstrations to skills (seed §5.2–5.3): the models of an abstraction library under a
//! wire [`SegmentParams`], each trajectory segmented (returns to its end as targets, eq. 5.5;
//! biased towards the changepoints of the earlier ones, §5.2.2) and merged into one skill tree,
//! then the tree's skills ([`crate::skills`]) and the wire reply. Used by the `cst/segment`
//! service, its streaming mode and `skillbus cst segment`; no I/O.

use skillbus_learn::AbstractionMap;
use skillbus_wire::keys::Name;
use skillbus_wire::msg::{
    Abstraction, Action, ActionSpace, EnvSpec, FourierSpec, SegmentInfo, SegmentParams,
    SegmentReply, SkillDef, SkillTree as WireTree, Trajectory, TrajectorySegments,
};

use crate::alignment::AlignmentBias;
use crate::config::SegmenterConfig;
use crate::error::CstError;
use crate::merge::MergeConfig;
use crate::model::Model;
use crate::prior::NoisePrior;
use crate::returns::returns;
use crate::segment::Segment;
use crate::segmenter::{Segmenter, StepControl};
use crate::skills::{ActionShape, Demonstration, SkillsConfig, skill_defs};
use crate::tree::SkillTree;

/// Everything a [`TreeBuilder`] needs: the models, their abstractions, the parameters.
#[derive(Debug, Clone)]
pub struct CstSetup {
    pub models: Vec<Model>,
    /// `abstractions[q]` is model q's abstraction, its Fourier spec the fit basis.
    pub abstractions: Vec<Abstraction>,
    pub segmenter: SegmenterConfig,
    pub merge: MergeConfig,
    /// γ of the returns to the end of a trajectory.
    pub gamma: f64,
    pub alignment_variance: Option<f64>,
    pub state_dim: usize,
    pub actions: ActionShape,
    /// Per motor modality, the models its segments may use (from `SegmentParams::modalities`).
    pub modalities: Vec<(String, Vec<usize>)>,
}

/// What the environment looks like, when no [`EnvSpec`] says it.
#[derive(Debug, Clone, PartialEq)]
pub struct EnvShape {
    pub state_dim: usize,
    pub actions: ActionShape,
    /// Scaling bounds of each state variable (for the initiation classifiers).
    pub bounds: Vec<(f64, f64)>,
}

impl EnvShape {
    /// From an environment's spec.
    pub fn from_spec(spec: &EnvSpec) -> EnvShape {
        EnvShape {
            state_dim: spec.variables.len(),
            actions: match &spec.actions {
                ActionSpace::Discrete { names } => ActionShape::Discrete(names.len()),
                ActionSpace::Continuous { dims } => ActionShape::Continuous(dims.len()),
            },
            bounds: spec.variables.iter().map(|v| (v.low, v.high)).collect(),
        }
    }

    /// From trajectories: the state dimension of the first, the actions (discrete: one more
    /// than the largest index; continuous: the first action's length), and the range each
    /// variable covers (widened by 1 where it is a single point).
    ///
    /// # Errors
    /// No trajectories, or no actions in the first.
    pub fn infer(trajectories: &[Trajectory]) -> Result<EnvShape, CstError> {
        let first = trajectories
            .first()
            .ok_or_else(|| CstError::Request("no trajectories".to_owned()))?;
        let state_dim = first.states.first().map_or(0, Vec::len);
        let actions = match first.actions.first() {
            Some(Action::Continuous(v)) => ActionShape::Continuous(v.len()),
            Some(Action::Discrete(_)) => {
                let most = trajectories
                    .iter()
                    .flat_map(|t| &t.actions)
                    .filter_map(|a| match a {
                        Action::Discrete(i) => Some(*i as usize),
                        Action::Continuous(_) => None,
                    })
                    .max()
                    .unwrap_or(0);
                ActionShape::Discrete(most + 1)
            }
            None => {
                return Err(CstError::Request(format!(
                    "trajectory {} has no steps",
                    first.id
                )));
            }
        };
        let mut bounds = vec![(f64::INFINITY, f64::NEG_INFINITY); state_dim];
        for s in trajectories.iter().flat_map(|t| &t.states) {
            for (b, &x) in bounds.iter_mut().zip(s) {
                if x.is_finite() {
                    *b = (b.0.min(x), b.1.max(x));
                }
            }
        }
        for b in &mut bounds {
            if b.0 >= b.1 || !b.0.is_finite() {
                let mid = if b.0.is_finite() { b.0 } else { 0.0 };
                *b = (mid - 0.5, mid + 0.5);
            }
        }
        Ok(EnvShape {
            state_dim,
            actions,
            bounds,
        })
    }
}

impl CstSetup {
    /// The models of `library` under `params` for an environment of `shape`: each abstraction
    /// with the merge basis `params.merge` (or its own) and a segmentation basis of
    /// `params.segment_order` of the same kind.
    ///
    /// # Errors
    /// An empty library, an abstraction that does not fit the environment, or bad parameters
    /// (each error names the parameter or abstraction).
    pub fn new(
        library: &[Abstraction],
        params: &SegmentParams,
        shape: &EnvShape,
    ) -> Result<CstSetup, CstError> {
        if library.is_empty() {
            return Err(CstError::NoModels);
        }
        let num_actions = match shape.actions {
            ActionShape::Discrete(n) => n,
            ActionShape::Continuous(_) => 1,
        };
        let mut abstractions = Vec::with_capacity(library.len());
        let mut models = Vec::with_capacity(library.len());
        for abs in library {
            let mut abs = abs.clone();
            if let Some(spec) = params.merge {
                abs.fourier = spec;
            }
            let map = AbstractionMap::new(&abs, shape.state_dim, num_actions)?;
            models.push(Model::from_abstraction(map, params.segment_order)?);
            abstractions.push(abs);
        }
        let prior = NoisePrior::read(
            params.noise_prior,
            params.noise_variance,
            params.noise_scale,
            params.weight_scale,
        )?;
        let merge_prior = match params.merge_prior {
            Some((s, b, d)) => NoisePrior::read(params.noise_prior, s, b, d)?,
            None => prior,
        };
        if !(params.gamma.is_finite() && (0.0..=1.0).contains(&params.gamma)) {
            return Err(CstError::Parameter {
                name: "gamma",
                value: params.gamma,
                reason: "must be in [0, 1]",
            });
        }
        if let Some(v) = params.alignment_variance {
            crate::error::check_positive("alignment_variance", v)?;
        }
        let segmenter = SegmenterConfig {
            gamma: 0.0,
            expected_length: params.expected_length,
            prior,
            max_particles: params.max_particles as usize,
            kept_particles: params.kept_particles as usize,
            seed: params.seed,
        };
        // Validates the configuration once, here.
        Segmenter::new(models.clone(), segmenter.clone())?;
        let mut modalities = Vec::with_capacity(params.modalities.len());
        for m in &params.modalities {
            let allowed: Vec<usize> = abstractions
                .iter()
                .enumerate()
                .filter(|(_, a)| a.name.starts_with(&m.prefix))
                .map(|(q, _)| q)
                .collect();
            if allowed.is_empty() {
                return Err(CstError::Request(format!(
                    "modality `{}`: no abstraction's name begins with `{}`",
                    m.mode, m.prefix
                )));
            }
            modalities.push((m.mode.clone(), allowed));
        }
        Ok(CstSetup {
            models,
            abstractions,
            segmenter,
            merge: MergeConfig {
                prior: merge_prior,
                require_overlap: params.require_overlap,
            },
            gamma: params.gamma,
            alignment_variance: params.alignment_variance,
            state_dim: shape.state_dim,
            actions: shape.actions,
            modalities,
        })
    }

    /// The Fourier spec of model q's fits.
    pub fn fit_basis(&self, q: usize) -> Option<FourierSpec> {
        self.abstractions.get(q).map(|a| a.fourier)
    }
}

/// A builder (no trajectories yet) and the configuration of its skills, for skills of env
/// `env` named `{id_prefix}-n{node}` by `agent`.
///
/// # Errors
/// A bad env name or id prefix (not key chunks), or as [`CstSetup::new`].
pub fn prepare(
    env: &str,
    abstractions: &[Abstraction],
    shape: EnvShape,
    params: &SegmentParams,
    id_prefix: &str,
    agent: &str,
) -> Result<(TreeBuilder, SkillsConfig), CstError> {
    for (what, name) in [("env", env), ("id prefix", id_prefix)] {
        Name::new(what, name).map_err(|e| CstError::Request(e.to_string()))?;
    }
    let setup = CstSetup::new(abstractions, params, &shape)?;
    let mut skills = SkillsConfig::new(
        env,
        id_prefix,
        setup.merge.prior,
        shape.bounds,
        shape.actions,
    );
    skills.agent = agent.to_owned();
    skills.seed = params.seed;
    Ok((TreeBuilder::new(setup), skills))
}

/// Trajectories segmented one by one and merged into one skill tree.
#[derive(Debug, Clone)]
pub struct TreeBuilder {
    setup: CstSetup,
    tree: SkillTree,
    trajectories: Vec<Trajectory>,
    chains: Vec<Vec<Segment>>,
    nodes: Vec<Vec<usize>>,
}

impl TreeBuilder {
    pub fn new(setup: CstSetup) -> TreeBuilder {
        TreeBuilder {
            tree: SkillTree::new(setup.merge.clone()),
            setup,
            trajectories: Vec::new(),
            chains: Vec::new(),
            nodes: Vec::new(),
        }
    }

    pub fn setup(&self) -> &CstSetup {
        &self.setup
    }

    pub fn tree(&self) -> &SkillTree {
        &self.tree
    }

    pub fn trajectories(&self) -> &[Trajectory] {
        &self.trajectories
    }

    /// The segments of chain c (trajectory c), first first.
    pub fn chain(&self, c: usize) -> Option<&[Segment]> {
        self.chains.get(c).map(Vec::as_slice)
    }

    /// The tree node of each segment of chain c.
    pub fn nodes_of(&self, c: usize) -> Option<&[usize]> {
        self.nodes.get(c).map(Vec::as_slice)
    }

    /// Segments `trajectory` (with the alignment bias of the earlier chains) and merges it into
    /// the tree; returns its chain index. A refused trajectory leaves the builder as it was,
    /// except after a failed factorisation while merging (not seen with finite data).
    ///
    /// # Errors
    /// A malformed trajectory (lengths, dimension, non-finite values), or as the segmenter.
    pub fn add(&mut self, trajectory: Trajectory) -> Result<usize, CstError> {
        trajectory.validate()?;
        let dim = trajectory.states.first().map_or(0, Vec::len);
        if dim != self.setup.state_dim {
            return Err(CstError::Dimension {
                what: "trajectory state",
                got: dim,
                expected: self.setup.state_dim,
            });
        }
        if trajectory.actions.is_empty() {
            return Err(CstError::Request(format!(
                "trajectory {} has no steps",
                trajectory.id
            )));
        }
        let bias = self.bias()?;
        let mut seg = Segmenter::new(self.setup.models.clone(), self.setup.segmenter.clone())?;
        let targets = returns(&trajectory.rewards, self.setup.gamma);
        for (t, (state, &y)) in trajectory.states.iter().zip(&targets).enumerate() {
            // State t is followed by action t (the last state by the last action's mode).
            let mode = trajectory
                .modes
                .get(t.min(trajectory.modes.len().saturating_sub(1)))
                .map(String::as_str);
            let switched = t > 0
                && mode != trajectory.modes.get(t - 1).map(String::as_str)
                && t < trajectory.modes.len();
            let models = mode.and_then(|m| {
                self.setup
                    .modalities
                    .iter()
                    .find(|(name, _)| mode_is(m, name))
                    .map(|(_, q)| q.as_slice())
            });
            let control = StepControl {
                changepoint_log_bias: bias.as_ref().map_or(0.0, |b| b.log_density(state)),
                force_changepoint: switched,
                models,
            };
            seg.step_with(state, y, &control)?;
        }
        let segments = seg.segments();
        let nodes = self.tree.add_chain(&segments)?;
        self.trajectories.push(trajectory);
        self.chains.push(segments);
        self.nodes.push(nodes);
        Ok(self.chains.len() - 1)
    }

    /// Isotropic Gaussians at the first state of every segment but the first of each earlier
    /// chain, or none before the first chain (or without an alignment variance).
    fn bias(&self) -> Result<Option<AlignmentBias>, CstError> {
        let Some(var) = self.setup.alignment_variance else {
            return Ok(None);
        };
        let centers: Vec<Vec<f64>> = self
            .chains
            .iter()
            .flat_map(|c| c.iter().skip(1).map(|s| s.start_state.clone()))
            .collect();
        if centers.is_empty() {
            return Ok(None);
        }
        AlignmentBias::new(centers, var).map(Some)
    }

    /// The skills of the tree (see [`skill_defs`]); `config.actions` should be the setup's.
    ///
    /// # Errors
    /// As [`skill_defs`].
    pub fn skill_defs(&self, config: &SkillsConfig) -> Result<Vec<SkillDef>, CstError> {
        let demos: Vec<Demonstration<'_>> = self
            .trajectories
            .iter()
            .zip(&self.chains)
            .map(|(trajectory, segments)| Demonstration {
                trajectory,
                segments,
            })
            .collect();
        skill_defs(
            &self.tree,
            &self.setup.models,
            &self.setup.abstractions,
            &demos,
            config,
        )
    }

    /// The wire reply: every trajectory's segments and the tree's skills.
    ///
    /// # Errors
    /// As [`skill_defs`].
    pub fn reply(&self, service: &str, config: &SkillsConfig) -> Result<SegmentReply, CstError> {
        let skills = self.skill_defs(config)?;
        let segments = self
            .trajectories
            .iter()
            .enumerate()
            .map(|(c, t)| TrajectorySegments {
                trajectory: t.id.clone(),
                segments: self.chains[c]
                    .iter()
                    .zip(&self.nodes[c])
                    .map(|(s, &n)| SegmentInfo {
                        start: s.start as u64,
                        end: s.end as u64,
                        model: self.setup.models[s.model].name().to_owned(),
                        skill: config.skill_id(n),
                    })
                    .collect(),
            })
            .collect();
        Ok(SegmentReply {
            service: service.to_owned(),
            segments,
            tree: WireTree {
                env: config.env.clone(),
                skills,
            },
        })
    }
}

/// Whether a trajectory's mode entry `step` is modality `name`: equal to it, or `name:` and a
/// piece label (so two runs of one modality apart can differ, and a changepoint separates them).
fn mode_is(step: &str, name: &str) -> bool {
    step.strip_prefix(name)
        .is_some_and(|rest| rest.is_empty() || rest.starts_with(':'))
}
