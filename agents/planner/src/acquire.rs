//! Skills from the robot's own solutions (seed §6.2), the same in process and over the bus: the
//! seeds of a run, the steps CST segments, the seed's CST parameters for the Red Room, and the
//! library's skills made from a segmentation — manipulation skills (over an `endpoint-{f}`
//! abstraction) fitted as linear splines and tagged with the object type they act on,
//! navigation skills kept but room-specific.

use skillbus_controllers::{Modality, StepRecord};
use skillbus_wire::msg::{
    EnvSpec, FourierKind, FourierSpec, Modality as WireModality, NoisePriorReading, SegmentParams,
    SegmentReply, SkillDef, SplinePolicy, StateFeature, Trajectory, Transition,
};

use crate::agent::Episode;
use crate::skill::{FIT_TOLERANCE, SplineSkill};

/// Most task-level decisions in one episode.
pub const MAX_DECISIONS: usize = 5_000;
/// Tag of a skill that moves the endpoint against an object (transferable).
pub const MANIPULATION_TAG: &str = "manipulation";
/// Tag of a skill that drives the robot (room-specific, not transferred).
pub const NAVIGATION_TAG: &str = "navigation";

/// The tag naming the object type a manipulation skill acts on.
pub fn object_tag(kind: &str) -> String {
    format!("object:{kind}")
}

/// The reset seeds of one run: episode `e` of any task resets with [`RunSeeds::episode`], the
/// demonstrations with [`RunSeeds::demo`], so a run over the bus and one in process see the
/// same rooms.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RunSeeds {
    pub base: u64,
    /// The run's index: also CST's seed.
    pub run: u64,
}

impl RunSeeds {
    pub fn new(seed: u64, run: u64) -> RunSeeds {
        RunSeeds {
            base: seed
                .wrapping_mul(1_000_003)
                .wrapping_add(run.wrapping_mul(10_000)),
            run,
        }
    }

    pub fn episode(&self, e: u64) -> u64 {
        self.base.wrapping_add(e)
    }

    pub fn demo(&self, d: u64) -> u64 {
        self.base.wrapping_add(5_000).wrapping_add(d)
    }
}

/// CST's parameters for the Red Room as the seed gives them (§6.2): a first-order Fourier
/// basis, k = 150, M = 60, N = 120, σ_v = 60², β_v = 10⁻⁶; merging with a fifth-order basis,
/// σ_v = 500², β_v = 10⁻⁶; wheels segments over torso abstractions, endpoint segments over
/// endpoint abstractions. σ_v is read as σ_v² in squared control steps of return (60 steps =
/// 6 s at 10 Hz: σ_v² = 36 s², and 500 steps = 50 s: 2500 s²): read in squared seconds
/// (3600 s²) the noise prior swamps every within-segment change of the return and CST picks
/// abstractions at random (docs/decisions/redroom.md).
pub fn seed_cst_params(seed: u64) -> SegmentParams {
    SegmentParams {
        segment_order: 1,
        merge: Some(FourierSpec {
            order: 5,
            kind: FourierKind::Full,
        }),
        expected_length: 150.0,
        max_particles: 120,
        kept_particles: 60,
        noise_variance: 36.0,
        noise_scale: 1e-6,
        weight_scale: 100.0,
        noise_prior: NoisePriorReading::Mode,
        merge_prior: Some((2500.0, 1e-6, 100.0)),
        gamma: 1.0,
        alignment_variance: None,
        require_overlap: false,
        seed,
        modalities: vec![
            WireModality {
                mode: "wheels".into(),
                prefix: "torso-".into(),
            },
            WireModality {
                mode: "endpoint".into(),
                prefix: "endpoint-".into(),
            },
        ],
    }
}

/// The whole low-level trajectory of an episode, each step's mode the modality of the
/// controller that chose it (what an agent publishes on `trajectories/{agent}/{episode}`).
pub fn whole_trajectory(episode: &Episode, id: &str, source: &str, env: &str) -> Trajectory {
    let steps: Vec<Transition> = episode
        .run
        .steps
        .iter()
        .map(|s| s.transition.clone())
        .collect();
    let mut t =
        Trajectory::from_transitions(id.to_owned(), source.to_owned(), env.to_owned(), &steps);
    t.modes = episode
        .run
        .steps
        .iter()
        .map(|s| s.modality.name().to_owned())
        .collect();
    t
}

/// The demonstration's steps that are segmented (seed §6.1.1: not the scans and orientation;
/// here also not withdrawing the arm, the navigation's precondition) as one trajectory, with
/// each step's mode `{modality}:{piece}` (a new piece after every left-out run, so a
/// changepoint separates them), and the indices of the kept steps.
pub fn segmentable(demo: &Episode, id: &str, source: &str, env: &str) -> (Trajectory, Vec<usize>) {
    let mut kept = Vec::new();
    let mut modes = Vec::new();
    let mut piece = 0usize;
    let mut previous_kept = true;
    for (i, s) in demo.run.steps.iter().enumerate() {
        let keep = segmented(s);
        if keep {
            if !previous_kept {
                piece += 1;
            }
            kept.push(i);
            modes.push(format!("{}:{piece}", s.modality.name()));
        }
        previous_kept = keep;
    }
    let steps: Vec<Transition> = kept
        .iter()
        .map(|&i| demo.run.steps[i].transition.clone())
        .collect();
    let mut t =
        Trajectory::from_transitions(id.to_owned(), source.to_owned(), env.to_owned(), &steps);
    t.modes = modes;
    (t, kept)
}

fn segmented(s: &StepRecord) -> bool {
    s.modality.segmented()
        && !(s.modality == Modality::Endpoint && s.controller.starts_with("endpoint(withdrawn"))
}

/// The library's skills from a segmentation of `demos` (in the request's order): every skill
/// of the merged tree, tagged `manipulation` and `object:{kind}` with a spline fitted to the
/// first demonstration segment merged into it when its abstraction is `endpoint-{f}`,
/// `navigation` otherwise; `agent` (whose demonstrations they were) is their provenance, the
/// segmenting service named in its note. Version 0: the store numbers them.
pub fn acquired_skills(
    spec: &EnvSpec,
    reply: &SegmentReply,
    demos: &[Trajectory],
    agent: &str,
) -> Vec<SkillDef> {
    reply
        .tree
        .skills
        .iter()
        .map(|def| {
            let mut def = def.clone();
            def.version = 0;
            def.provenance.agent = agent.to_owned();
            def.provenance.note =
                format!("segmented by {}; {}", reply.service, def.provenance.note);
            let first = reply.segments.iter().zip(demos).find_map(|(segs, t)| {
                segs.segments
                    .iter()
                    .find(|s| s.skill == def.id)
                    .map(|s| (t, s.start as usize, s.end as usize))
            });
            let spline = first.and_then(|(t, start, end)| {
                manipulation_skill(spec, &def.abstraction.name, t, start, end)
            });
            match spline {
                Some(skill) => {
                    def.name = skill.name.clone();
                    def.tags.push(MANIPULATION_TAG.to_owned());
                    def.tags.push(object_tag(&skill.kind));
                    def.replay = Some(skill.policy());
                }
                None => def.tags.push(NAVIGATION_TAG.to_owned()),
            }
            def
        })
        .collect()
}

/// The manipulation skills among `defs` whose object type is one of `kinds` (all when `None`),
/// as replayable splines, in id order (the order the planner breaks ties in).
pub fn transferable(defs: &[SkillDef], kinds: Option<&[String]>) -> Vec<SplineSkill> {
    let mut out: Vec<(String, SplineSkill)> = defs
        .iter()
        .filter_map(|d| Some((d.id.clone(), SplineSkill::from_def(d)?)))
        .filter(|(_, s)| kinds.is_none_or(|k| k.contains(&s.kind)))
        .collect();
    out.sort_by(|a, b| a.0.cmp(&b.0));
    out.into_iter().map(|(_, s)| s).collect()
}

/// A segment over an `endpoint-{f}` abstraction becomes a skill on `f`'s kind: a linear spline
/// through its endpoint variables.
fn manipulation_skill(
    spec: &EnvSpec,
    abstraction: &str,
    t: &Trajectory,
    start: usize,
    end: usize,
) -> Option<SplineSkill> {
    let feature = abstraction.strip_prefix("endpoint-")?;
    let kind = spec
        .geometry
        .as_ref()?
        .features
        .iter()
        .find(|f| f.name == feature)?
        .kind
        .clone();
    let abs = spec.abstractions.iter().find(|a| a.name == abstraction)?;
    let idx: Vec<usize> = abs
        .features
        .iter()
        .filter_map(|f| match f {
            StateFeature::Var(i) => Some(*i as usize),
            _ => None,
        })
        .collect();
    let [a, b, c] = idx[..] else {
        return None;
    };
    let last = t.states.len().checked_sub(1)?;
    let points: Vec<[f64; 3]> = t.states[start.min(last)..=end.min(last)]
        .iter()
        .map(|s| [s[a], s[b], s[c]])
        .collect();
    Some(SplineSkill::fit(
        &format!("{kind}-{start}"),
        &kind,
        &points,
        FIT_TOLERANCE,
    ))
}

impl SplineSkill {
    /// The wire form of the spline (a `SkillDef`'s `replay`).
    pub fn policy(&self) -> SplinePolicy {
        SplinePolicy {
            knots: self.knots.iter().map(|k| k.to_vec()).collect(),
        }
    }

    /// The spline skill a library skill holds: its replay spline of 3-vectors and the object
    /// type of its `object:{kind}` tag; `None` for any other skill.
    pub fn from_def(def: &SkillDef) -> Option<SplineSkill> {
        if !def.tags.iter().any(|t| t == MANIPULATION_TAG) {
            return None;
        }
        let kind = def.tags.iter().find_map(|t| t.strip_prefix("object:"))?;
        let knots = def
            .replay
            .as_ref()?
            .knots
            .iter()
            .map(|k| <[f64; 3]>::try_from(k.as_slice()).ok())
            .collect::<Option<Vec<_>>>()?;
        if knots.is_empty() {
            return None;
        }
        Some(SplineSkill {
            name: def.name.clone(),
            kind: kind.to_owned(),
            knots,
        })
    }
}
