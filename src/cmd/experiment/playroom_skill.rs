//! `skillbus experiment playroom-skill`: one Playroom option learned on its own (seed Fig. 4.8):
//! steps per episode with no abstraction, with the correct abstraction, and with the
//! abstraction and initial value function chosen by selection from 20 sample trajectories of
//! the optimal or the random policy.

use std::time::Instant;

use anyhow::{Context, Result, bail};
use clap::{Args, ValueEnum};
use skillbus_experiments::{Condition, EpisodeRecord, RunContext, run_experiment};
use skillbus_playroom::{PlayroomConfig, PlayroomError, SkillLearner, SkillStart};
use skillbus_sim::playroom::{OptionTarget, SamplePolicy};

use super::super::playroom_args::OptionLearningArgs;
use super::steps::{write_step_tests, write_steps};
use super::{HarnessArgs, write_results};

/// The experiment's conditions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Which {
    None,
    Given,
    SelectionOptimal,
    SelectionRandom,
}

impl Which {
    fn name(self) -> &'static str {
        match self {
            Which::None => "none",
            Which::Given => "given",
            Which::SelectionOptimal => "selection-optimal",
            Which::SelectionRandom => "selection-random",
        }
    }
}

#[derive(Debug, Args)]
pub struct PlayroomSkillArgs {
    #[command(flatten)]
    pub harness: HarnessArgs,
    #[command(flatten)]
    pub learning: OptionLearningArgs,
    /// The option target, `effector-object` (e.g. `hand-ball`).
    #[arg(long, default_value = "hand-ball")]
    pub target: String,
    /// Step cap per episode.
    #[arg(long, default_value_t = 10_000)]
    pub max_steps: u64,
    /// Sample trajectories for selection.
    #[arg(long, default_value_t = 20)]
    pub samples: usize,
    /// Step cap of a sample trajectory (those that do not reach the target are drawn again).
    #[arg(long, default_value_t = 5000)]
    pub sample_max_steps: usize,
    /// Conditions to run.
    #[arg(
        long,
        value_enum,
        value_delimiter = ',',
        default_value = "none,given,selection-optimal,selection-random"
    )]
    pub conditions: Vec<Which>,
}

pub fn playroom_skill(a: PlayroomSkillArgs) -> Result<()> {
    let target = OptionTarget::all()
        .into_iter()
        .find(|t| t.name() == a.target)
        .with_context(|| format!("unknown option target {:?}", a.target))?;
    if a.conditions.is_empty() {
        bail!("no conditions to run");
    }
    let mut cfg = PlayroomConfig::default();
    a.learning.apply(&mut cfg);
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
    let result = run_experiment(&conditions, &a.harness.config())?;
    let elapsed = started.elapsed().as_secs_f64();
    let (dir, mut files) = write_results(&result, &a.harness, elapsed)?;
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
        println!(
            "{}: learned in the correct abstraction in {correct} of {} runs",
            c.name,
            c.runs.len()
        );
    }
    let title = format!("playroom-skill ({})", a.target);
    files.extend(write_steps(&result, &dir, &title)?);
    let e = a.harness.episodes;
    let windows = [0..10.min(e), e.saturating_sub(10)..e];
    let pairs = [
        ("given", "none"),
        ("selection-optimal", "given"),
        ("selection-random", "given"),
        ("selection-optimal", "none"),
        ("selection-random", "none"),
    ];
    files.push(write_step_tests(&result, &pairs, &windows, &dir)?);
    println!("wall time {elapsed:.1} s");
    for p in files {
        println!("wrote {}", p.display());
    }
    Ok(())
}
