//! The playroom-skill experiment: one Playroom option learned on its own (seed Fig. 4.8):
//! steps per episode with no abstraction, with the correct abstraction, and with the
//! abstraction and initial value function chosen by selection from 20 sample trajectories of
//! the optimal or the random policy.

use std::time::Instant;

use std::path::{Path, PathBuf};

use skillbus_playroom::{PlayroomConfig, PlayroomError, SkillLearner, SkillStart};
use skillbus_sim::playroom::{OptionTarget, SamplePolicy};

use super::Result;
use super::steps::{write_step_tests, write_steps};
use crate::{
    Condition, EpisodeRecord, ExperimentError, HarnessConfig, RunContext, run_experiment,
    summary_lines, write_results,
};

/// The experiment's conditions.
/// A condition of the experiment: how the option starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Which {
    None,
    Given,
    SelectionOptimal,
    SelectionRandom,
}

impl Which {
    pub fn name(self) -> &'static str {
        match self {
            Which::None => "none",
            Which::Given => "given",
            Which::SelectionOptimal => "selection-optimal",
            Which::SelectionRandom => "selection-random",
        }
    }
}

/// One Playroom option learned alone (seed Fig. 4.8).
#[derive(Debug, Clone)]
pub struct PlayroomSkillStudy {
    pub playroom: PlayroomConfig,
    /// The option target's name (e.g. `hand-ball`).
    pub target: String,
    /// Step cap of an option episode.
    pub max_steps: u64,
    /// Sample trajectories for selection, and their step cap.
    pub samples: usize,
    pub sample_max_steps: usize,
    pub conditions: Vec<Which>,
    pub harness: HarnessConfig,
}

/// Runs the conditions, writes the CSVs, figures and `step-tests.csv` into `dir`; returns the
/// files and the lines to print.
///
/// # Errors
/// An unknown target, no conditions, a failed run, a file that cannot be written.
pub fn playroom_skill(a: &PlayroomSkillStudy, dir: &Path) -> Result<(Vec<PathBuf>, Vec<String>)> {
    let target = OptionTarget::all()
        .into_iter()
        .find(|t| t.name() == a.target)
        .ok_or_else(|| ExperimentError::Invalid(format!("unknown option target {:?}", a.target)))?;
    if a.conditions.is_empty() {
        return Err(ExperimentError::Invalid("no conditions to run".into()));
    }
    let cfg = a.playroom;
    let (max_steps, samples, sample_max) = (a.max_steps, a.samples, a.sample_max_steps);
    let conditions: Vec<Condition<'_>> = a
        .conditions
        .iter()
        .map(|&which| {
            let start = match which {
                Which::None => SkillStart::None,
                Which::Given => SkillStart::Given,
                Which::SelectionOptimal | Which::SelectionRandom => SkillStart::Selected {
                    policy: if which == Which::SelectionOptimal {
                        SamplePolicy::Optimal
                    } else {
                        SamplePolicy::Random
                    },
                    samples,
                    max_steps: sample_max,
                },
            };
            Condition::from_fn(
                which.name(),
                move |ctx: RunContext, emit: &mut dyn FnMut(EpisodeRecord)| {
                    let mut learner = SkillLearner::new(target, start, &cfg, max_steps, ctx.seed)?;
                    // The abstraction learned in is reported with the first episode.
                    let chosen = vec![(learner.abstraction().to_owned(), 1)];
                    for e in 0..ctx.episodes {
                        let rec = learner.episode()?;
                        emit(if e == 0 {
                            rec.with_options(chosen.clone())
                        } else {
                            rec
                        });
                    }
                    Ok::<(), PlayroomError>(())
                },
            )
        })
        .collect();
    let started = Instant::now();
    let result = run_experiment(&conditions, &a.harness)?;
    let elapsed = started.elapsed().as_secs_f64();
    let mut files = write_results(&result, dir)?;
    let mut lines = summary_lines(&result, a.harness.episodes, elapsed);
    for c in &result.conditions {
        let correct = c
            .runs
            .iter()
            .filter(|r| {
                r.episodes
                    .first()
                    .is_some_and(|e| e.options_used.iter().any(|(n, _)| *n == a.target))
            })
            .count();
        lines.push(format!(
            "{}: learned in the correct abstraction in {correct} of {} runs",
            c.name,
            c.runs.len()
        ));
    }
    let title = format!("playroom-skill ({})", a.target);
    files.extend(write_steps(&result, dir, &title)?);
    let e = a.harness.episodes;
    let windows = [0..10.min(e), e.saturating_sub(10)..e];
    let pairs = [
        ("given", "none"),
        ("selection-optimal", "given"),
        ("selection-random", "given"),
        ("selection-optimal", "none"),
        ("selection-random", "none"),
    ];
    let (tests, test_lines) = write_step_tests(&result, &pairs, &windows, dir)?;
    files.push(tests);
    lines.extend(test_lines);
    lines.push(format!("wall time {elapsed:.1} s"));
    Ok((files, lines))
}
