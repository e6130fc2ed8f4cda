//! `experiment redroom` (seed §6.2): the robot learns task 1 by sequencing its innate
//! controllers (Fig. 6.4), demonstrates the learned solution five times, segments the
//! demonstrations with CST into skills (Table 6.1, Fig. 6.5), keeps the manipulation skills,
//! and first completes task 2 with innate controllers only or with the acquired skills
//! (Fig. 6.6, Welch's test).

use rayon::prelude::*;
use skillbus_controllers::{Modality, RobotView, StepRecord};
use skillbus_cst::pipeline::{EnvShape, prepare};
use skillbus_planner::{Episode, PlannerConfig, SplineSkill, TaskAgent};
use skillbus_sim::redroom::{RedRoom, RedRoomOptions, Room};
use skillbus_stats::{WelchTest, welch};
use skillbus_wire::Env;
use skillbus_wire::msg::{
    FourierKind, FourierSpec, Modality as WireModality, NoisePriorReading, SegmentParams,
    Trajectory, Transition,
};

use super::Result;
use crate::{Context, ExperimentError};

/// Longest a learning episode may run, in control steps (2 simulated hours).
pub const EPISODE_CAP: u64 = 72_000;
/// Most decisions in one episode.
pub const MAX_DECISIONS: usize = 5_000;

/// The experiment's settings.
#[derive(Debug, Clone)]
pub struct RedRoomStudy {
    pub task1: Room,
    pub task2: Room,
    pub runs: usize,
    /// Learning episodes of task 1.
    pub episodes: usize,
    /// Demonstrations of the learned solution given to CST.
    pub demos: usize,
    pub seed: u64,
    /// CST's parameters (default: the seed's, §6.2).
    pub cst: SegmentParams,
    pub threads: usize,
}

/// CST's parameters for the Red Room as the seed gives them (§6.2): a first-order Fourier
/// basis, k = 150, M = 60, N = 120, σ_v = 60², β_v = 10⁻⁶; merging with a fifth-order basis,
/// σ_v = 500², β_v = 10⁻⁶; wheels segments over torso abstractions, endpoint segments over
/// endpoint abstractions. σ_v is read as σ_v² in squared control steps of return (60 steps =
/// 6 s at 10 Hz: σ_v² = 36 s², and 500 steps = 50 s: 2500 s²): read in squared seconds
/// (3600 s²) the noise prior swamps every within-segment change of the return and CST picks
/// abstractions at random (docs/decisions/redroom.md).
pub fn seed_cst_params() -> SegmentParams {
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
        seed: 0,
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

/// One run of the experiment.
#[derive(Debug, Clone)]
pub struct RunResult {
    /// Task 1, minutes per learning episode.
    pub task1_minutes: Vec<f64>,
    /// Task-level decisions of the last learning episode.
    pub final_sequence: Vec<String>,
    /// The demonstrations' segmentations: per demonstration, its skills.
    pub segmentations: Vec<Vec<SkillRow>>,
    /// The manipulation skills kept (from the first demonstration).
    pub skills: Vec<SplineSkill>,
    /// The first demonstration's path (x, y of its segmented steps), one piece per skill,
    /// labelled `{letter} {abstraction}` (Fig. 6.5).
    pub segmented_path: Path2,
    /// Simulated minutes of each demonstration.
    pub demo_minutes: Vec<f64>,
    /// Task 2, minutes to the first completion: innate controllers only, then with skills.
    pub task2_innate: f64,
    pub task2_skills: f64,
    /// Task 2's decisions up to the first completion (name, seconds), per condition.
    pub task2_decisions: [Vec<(String, f64)>; 2],
}

/// A path drawn in labelled pieces: (label, points).
pub type Path2 = Vec<(String, Vec<[f64; 2]>)>;

/// The demonstrations' table rows, the skills kept, and the first demonstration's path.
type Segmented = (Vec<Vec<SkillRow>>, Vec<SplineSkill>, Path2);

/// One segment of a demonstration, as Table 6.1 lists it.
#[derive(Debug, Clone, PartialEq)]
pub struct SkillRow {
    pub letter: char,
    pub abstraction: String,
    /// The controllers whose steps the segment covers, with the share of each it covers.
    pub description: String,
    /// Steps of the demonstration (its segmented steps only).
    pub start: usize,
    pub end: usize,
}

/// What the experiment returns.
#[derive(Debug, Clone)]
pub struct RedRoomResult {
    pub runs: Vec<RunResult>,
    pub test: WelchTest,
}

fn env(room: &Room) -> RedRoom {
    RedRoom::new(
        room.clone(),
        RedRoomOptions {
            max_steps: Some(EPISODE_CAP),
            ..RedRoomOptions::default()
        },
    )
}

impl RedRoomStudy {
    /// Runs every run (in parallel on `threads` threads).
    ///
    /// # Errors
    /// A bad room, a failed environment step, CST refusing its parameters.
    pub fn run(&self) -> Result<RedRoomResult> {
        if self.runs < 2 || self.episodes == 0 || self.demos == 0 {
            return Err(ExperimentError::Invalid(
                "redroom needs at least 2 runs, 1 episode and 1 demonstration".into(),
            ));
        }
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(self.threads.max(1))
            .build()
            .context("starting the thread pool")?;
        let runs: Vec<RunResult> = pool.install(|| {
            (0..self.runs)
                .into_par_iter()
                .map(|r| self.one_run(r as u64))
                .collect::<Result<Vec<_>>>()
        })?;
        let innate: Vec<f64> = runs.iter().map(|r| r.task2_innate).collect();
        let skills: Vec<f64> = runs.iter().map(|r| r.task2_skills).collect();
        Ok(RedRoomResult {
            test: welch(&innate, &skills),
            runs,
        })
    }

    fn one_run(&self, r: u64) -> Result<RunResult> {
        let base = self.seed.wrapping_mul(1_000_003).wrapping_add(r * 10_000);
        let dt = 1.0 / RedRoomOptions::default().hz;
        // Task 1: learn.
        let mut task1 = env(&self.task1);
        let view = RobotView::from_spec(task1.spec())
            .map_err(|e| ExperimentError::Invalid(e.to_string()))?;
        let mut agent = TaskAgent::new(view.clone(), PlannerConfig::default(), &[], dt);
        let mut task1_minutes = Vec::with_capacity(self.episodes);
        let mut final_sequence = Vec::new();
        for e in 0..self.episodes as u64 {
            let obs = task1.reset(Some(base + e)).context("resetting task 1")?;
            let ep = agent
                .run_episode(&mut task1, obs.state, MAX_DECISIONS)
                .context("stepping task 1")?;
            task1_minutes.push(ep.seconds(dt) / 60.0);
            final_sequence = ep.decisions.iter().map(|d| d.name.clone()).collect();
        }
        // Demonstrations of the learned solution: the model exploited, nothing new tried.
        let exploit = PlannerConfig {
            untried: -1e9,
            ..*agent.planner().config()
        };
        agent.planner_mut().set_config(exploit);
        let mut demos = Vec::with_capacity(self.demos);
        for d in 0..self.demos as u64 {
            let obs = task1
                .reset(Some(base + 5_000 + d))
                .context("resetting task 1")?;
            demos.push(
                agent
                    .run_episode(&mut task1, obs.state, MAX_DECISIONS)
                    .context("demonstrating task 1")?,
            );
        }
        let (segmentations, skills, segmented_path) = self.segment(&task1, &demos, r)?;
        let demo_minutes = demos.iter().map(|d| d.seconds(dt) / 60.0).collect();

        // Task 2: first completion with innate controllers only, and with the skills.
        let mut task2 = env(&self.task2);
        let view2 = RobotView::from_spec(task2.spec())
            .map_err(|e| ExperimentError::Invalid(e.to_string()))?;
        let mut first_completion = |config: PlannerConfig, skills: &[SplineSkill], salt: u64| {
            let mut agent = TaskAgent::new(view2.clone(), config, skills, dt);
            let mut seconds = 0.0;
            let mut decisions = Vec::new();
            for e in 0..20u64 {
                let obs = task2
                    .reset(Some(base + 7_000 + salt + e))
                    .context("resetting task 2")?;
                let ep = agent
                    .run_episode(&mut task2, obs.state, MAX_DECISIONS)
                    .context("stepping task 2")?;
                seconds += ep.seconds(dt);
                decisions.extend(ep.decisions.iter().map(|d| (d.name.clone(), d.seconds)));
                if ep.solved {
                    break;
                }
            }
            Ok::<(f64, Vec<(String, f64)>), ExperimentError>((seconds / 60.0, decisions))
        };
        let (task2_innate, innate_decisions) = first_completion(PlannerConfig::default(), &[], 0)?;
        let (task2_skills, skill_decisions) = first_completion(
            PlannerConfig {
                prefer_skills: true,
                ..PlannerConfig::default()
            },
            &skills,
            0,
        )?;
        Ok(RunResult {
            task1_minutes,
            final_sequence,
            segmentations,
            skills,
            segmented_path,
            demo_minutes,
            task2_innate,
            task2_skills,
            task2_decisions: [innate_decisions, skill_decisions],
        })
    }

    /// CST on the demonstrations: the table rows of each, and the manipulation skills of the
    /// first, each fitted as a linear spline to its segment.
    fn segment(&self, env: &RedRoom, demos: &[Episode], r: u64) -> Result<Segmented> {
        let spec = env.spec();
        let params = SegmentParams {
            seed: self.cst.seed.wrapping_add(r),
            ..self.cst.clone()
        };
        let (mut builder, _) = prepare(
            "redroom",
            &spec.abstractions,
            EnvShape::from_spec(spec),
            &params,
            "redroom",
            "experiment",
        )?;
        let mut rows = Vec::with_capacity(demos.len());
        let mut skills = Vec::new();
        let mut path = Vec::new();
        for (d, demo) in demos.iter().enumerate() {
            let (trajectory, kept) = segmentable(demo, &format!("demo-{d}"));
            let c = builder.add(trajectory.clone())?;
            let segments = builder.chain(c).unwrap_or(&[]).to_vec();
            let mut table = Vec::with_capacity(segments.len());
            for (i, seg) in segments.iter().enumerate() {
                let abstraction = spec.abstractions[seg.model].name.clone();
                table.push(SkillRow {
                    letter: char::from(b'a' + (i % 26) as u8),
                    description: describe(demo, &kept, seg.start, seg.end),
                    abstraction: abstraction.clone(),
                    start: seg.start,
                    end: seg.end,
                });
                if d == 0 {
                    let end = seg.end.min(trajectory.states.len() - 1);
                    path.push((
                        format!("{} {abstraction}", table[i].letter),
                        trajectory.states[seg.start..=end]
                            .iter()
                            .map(|s| [s[0], s[1]])
                            .collect(),
                    ));
                    if let Some(skill) =
                        manipulation_skill(spec, &abstraction, &trajectory, seg.start, seg.end)
                    {
                        skills.push(skill);
                    }
                }
            }
            rows.push(table);
        }
        Ok((rows, skills, path))
    }
}

/// The demonstration's steps that are segmented (seed §6.1.1: not the scans and orientation;
/// here also not withdrawing the arm, the navigation's precondition) as one trajectory, with
/// each step's mode `{modality}:{piece}` (a new piece after every left-out run, so a
/// changepoint separates them), and the indices of the kept steps.
pub fn segmentable(demo: &Episode, id: &str) -> (Trajectory, Vec<usize>) {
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
        Trajectory::from_transitions(id.to_owned(), "redroom".into(), "redroom".into(), &steps);
    t.modes = modes;
    (t, kept)
}

fn segmented(s: &StepRecord) -> bool {
    s.modality.segmented()
        && !(s.modality == Modality::Endpoint && s.controller.starts_with("endpoint(withdrawn"))
}

/// The controllers a segment's steps came from, each with the share of its steps covered.
fn describe(demo: &Episode, kept: &[usize], start: usize, end: usize) -> String {
    let mut parts: Vec<(String, usize)> = Vec::new();
    for &i in &kept[start.min(kept.len())..end.min(kept.len())] {
        let c = &demo.run.steps[i].controller;
        match parts.last_mut() {
            Some((name, n)) if name == c => *n += 1,
            _ => parts.push((c.clone(), 1)),
        }
    }
    parts
        .iter()
        .map(|(name, n)| {
            let total = demo
                .run
                .steps
                .iter()
                .filter(|s| &s.controller == name)
                .count();
            if *n == total {
                name.clone()
            } else {
                format!("{name} ({:.0} %)", 100.0 * *n as f64 / total.max(1) as f64)
            }
        })
        .collect::<Vec<_>>()
        .join(" + ")
}

/// A segment over an `endpoint-{f}` abstraction becomes a skill on `f`'s kind: a linear spline
/// through its endpoint variables.
fn manipulation_skill(
    spec: &skillbus_wire::msg::EnvSpec,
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
            skillbus_wire::msg::StateFeature::Var(i) => Some(*i as usize),
            _ => None,
        })
        .collect();
    if idx.len() != 3 {
        return None;
    }
    let points: Vec<[f64; 3]> = t.states[start..=end.min(t.states.len() - 1)]
        .iter()
        .map(|s| [s[idx[0]], s[idx[1]], s[idx[2]]])
        .collect();
    Some(SplineSkill::fit(
        &format!("{kind}-{start}"),
        &kind,
        &points,
        skillbus_planner::skill::FIT_TOLERANCE,
    ))
}
