//! `experiment redroom` (seed §6.2): the robot learns task 1 by sequencing its innate
//! controllers (Fig. 6.4), demonstrates the learned solution five times, segments the
//! demonstrations with CST into skills (Table 6.1, Fig. 6.5), keeps the manipulation skills,
//! and first completes task 2 with innate controllers only or with the acquired skills
//! (Fig. 6.6, Welch's test).

use rayon::prelude::*;
use skillbus_controllers::RobotView;
use skillbus_cst::pipeline::{EnvShape, prepare};
use skillbus_planner::acquire::MAX_DECISIONS;
use skillbus_planner::{
    Episode, PlannerConfig, RunSeeds, SplineSkill, TaskAgent, acquired_skills, segmentable,
    transferable,
};
use skillbus_sim::redroom::{RedRoom, RedRoomOptions, Room};
use skillbus_stats::{WelchTest, welch};
use skillbus_wire::Env;
use skillbus_wire::msg::{SegmentParams, SkillDef};

use super::Result;
use crate::{Context, ExperimentError};

/// Longest a learning episode may run, in control steps (2 simulated hours).
pub const EPISODE_CAP: u64 = 72_000;
/// Most episodes of task 2 before its first completion counts as not reached.
pub const TASK2_EPISODES: u64 = 20;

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

/// CST's parameters for the Red Room as the seed gives them (§6.2), with seed 0.
pub fn seed_cst_params() -> SegmentParams {
    skillbus_planner::seed_cst_params(0)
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
    /// Every skill of the merged tree as the library would store it.
    pub library: Vec<SkillDef>,
    /// The manipulation skills transferred (from the first demonstration).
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

/// The demonstrations' table rows, the library's skills, and the first demonstration's path.
type Segmented = (Vec<Vec<SkillRow>>, Vec<SkillDef>, Path2);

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
                .map(|r| self.run_one(r as u64))
                .collect::<Result<Vec<_>>>()
        })?;
        let innate: Vec<f64> = runs.iter().map(|r| r.task2_innate).collect();
        let skills: Vec<f64> = runs.iter().map(|r| r.task2_skills).collect();
        Ok(RedRoomResult {
            test: welch(&innate, &skills),
            runs,
        })
    }

    /// Run `r` alone: the same seeds (`RunSeeds::new(seed, r)`) as `skillbus agent redroom
    /// --seed {seed} --run {r}` over the bus.
    ///
    /// # Errors
    /// As [`RedRoomStudy::run`].
    pub fn run_one(&self, r: u64) -> Result<RunResult> {
        let seeds = RunSeeds::new(self.seed, r);
        let dt = 1.0 / RedRoomOptions::default().hz;
        // Task 1: learn.
        let mut task1 = env(&self.task1);
        let view = RobotView::from_spec(task1.spec())
            .map_err(|e| ExperimentError::Invalid(e.to_string()))?;
        let mut agent = TaskAgent::new(view.clone(), PlannerConfig::default(), &[], dt);
        let mut task1_minutes = Vec::with_capacity(self.episodes);
        let mut final_sequence = Vec::new();
        for e in 0..self.episodes as u64 {
            let obs = task1
                .reset(Some(seeds.episode(e)))
                .context("resetting task 1")?;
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
                .reset(Some(seeds.demo(d)))
                .context("resetting task 1")?;
            demos.push(
                agent
                    .run_episode(&mut task1, obs.state, MAX_DECISIONS)
                    .context("demonstrating task 1")?,
            );
        }
        let (segmentations, library, segmented_path) = self.segment(&task1, &demos, r)?;
        let skills = transferable(&library, None);
        let demo_minutes = demos.iter().map(|d| d.seconds(dt) / 60.0).collect();

        // Task 2: first completion with innate controllers only, and with the skills.
        let mut task2 = env(&self.task2);
        let view2 = RobotView::from_spec(task2.spec())
            .map_err(|e| ExperimentError::Invalid(e.to_string()))?;
        let mut first_completion = |config: PlannerConfig, skills: &[SplineSkill]| {
            let mut agent = TaskAgent::new(view2.clone(), config, skills, dt);
            let mut seconds = 0.0;
            let mut decisions = Vec::new();
            for e in 0..TASK2_EPISODES {
                let obs = task2
                    .reset(Some(seeds.episode(e)))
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
        let (task2_innate, innate_decisions) = first_completion(PlannerConfig::default(), &[])?;
        let (task2_skills, skill_decisions) = first_completion(
            PlannerConfig {
                prefer_skills: true,
                ..PlannerConfig::default()
            },
            &skills,
        )?;
        Ok(RunResult {
            task1_minutes,
            final_sequence,
            segmentations,
            library,
            skills,
            segmented_path,
            demo_minutes,
            task2_innate,
            task2_skills,
            task2_decisions: [innate_decisions, skill_decisions],
        })
    }

    /// CST on the demonstrations, as the CST service would answer them: the table rows of
    /// each, the library's skills, and the first demonstration's path.
    fn segment(&self, env: &RedRoom, demos: &[Episode], r: u64) -> Result<Segmented> {
        let spec = env.spec();
        let params = SegmentParams {
            seed: self.cst.seed.wrapping_add(r),
            ..self.cst.clone()
        };
        let (mut builder, config) = prepare(
            "redroom",
            &spec.abstractions,
            EnvShape::from_spec(spec),
            &params,
            &format!("run{r}"),
            "experiment",
        )?;
        let mut trajectories = Vec::with_capacity(demos.len());
        let mut kept = Vec::with_capacity(demos.len());
        for (d, demo) in demos.iter().enumerate() {
            let (t, k) = segmentable(demo, &format!("demo-{d}"), "experiment", "redroom");
            builder.add(t.clone())?;
            trajectories.push(t);
            kept.push(k);
        }
        let reply = builder.reply("experiment", &config)?;
        let library = acquired_skills(spec, &reply, &trajectories, "experiment");
        let mut rows = Vec::with_capacity(demos.len());
        let mut path = Vec::new();
        for (d, chain) in reply.segments.iter().enumerate() {
            let mut table = Vec::with_capacity(chain.segments.len());
            for (i, seg) in chain.segments.iter().enumerate() {
                let (start, end) = (seg.start as usize, seg.end as usize);
                let letter = char::from(b'a' + (i % 26) as u8);
                if d == 0 {
                    let states = &trajectories[d].states;
                    path.push((
                        format!("{letter} {}", seg.model),
                        states[start..=end.min(states.len() - 1)]
                            .iter()
                            .map(|s| [s[0], s[1]])
                            .collect(),
                    ));
                }
                table.push(SkillRow {
                    letter,
                    description: describe(&demos[d], &kept[d], start, end),
                    abstraction: seg.model.clone(),
                    start,
                    end,
                });
            }
            rows.push(table);
        }
        Ok((rows, library, path))
    }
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
