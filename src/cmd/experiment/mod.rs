//! `skillbus experiment …`: the seed's experiments, run in process through the harness, written
//! as CSV and drawn as figures. One file per experiment; this one has what they share.

mod abstraction;
mod chaining;
mod cst;
mod cst_agents;
mod flat;
mod playroom;
mod playroom_skill;
mod redroom;

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::{Args, Subcommand};
use skillbus_experiments::{ExperimentResult, HarnessConfig, Progress};
use skillbus_sim::pinball::{PinballConfig, Rules};

use super::sim::RulesArg;

#[derive(Debug, Subcommand)]
pub enum ExperimentCommand {
    /// The flat (no options) Sarsa learner on Pinball (seed §3.3.1's baseline).
    PinballFlat(flat::PinballFlatArgs),
    /// Flat, skill-chaining and given-options agents on Pinball side by side (seed Fig. 3.4
    /// and 3.7), with a sample trajectory (Fig. 3.5) and initiation sets (Fig. 3.6).
    PinballChaining(Box<chaining::PinballChainingArgs>),
    /// Fraction of correct abstraction selections against the number of sample trajectories
    /// of a Playroom option, for several ρ and basis orders (seed Fig. 4.5, 4.6).
    AbstractionAccuracy(abstraction::AccuracyArgs),
    /// Mean selection confidence for the correct abstraction (seed Fig. 4.7).
    AbstractionConfidence(abstraction::ConfidenceArgs),
    /// One Playroom option learned alone with no, the given, or a selected abstraction
    /// (seed Fig. 4.8).
    PlayroomSkill(playroom_skill::PlayroomSkillArgs),
    /// Overall Playroom learning curves of the four option kinds (seed Fig. 4.9).
    Playroom(Box<playroom::PlayroomExperimentArgs>),
    /// The Red Room (seed §6.2): learn task 1 with innate controllers, extract skills from its
    /// solutions with CST, first-complete task 2 with and without them (Fig. 6.4–6.6, Table 6.1).
    Redroom(Box<redroom::RedroomArgs>),
    /// CST on the Pinball demonstration pairs (seed §5.3.1): segmentation with the alignment
    /// bias, merging into skill trees, seed Fig. 5.7.
    PinballCst(cst::PinballCstArgs),
    /// Learning curves of CST agents (options from the demonstrations' skill trees), skill
    /// chaining from scratch and given pre-learned options (seed Fig. 5.9), Welch tests.
    PinballCstAgents(Box<cst_agents::PinballCstAgentsArgs>),
}

/// How many runs, episodes, and where results go: shared by every experiment.
#[derive(Debug, Args)]
pub struct HarnessArgs {
    /// Independent runs.
    #[arg(long, default_value_t = 10)]
    pub runs: usize,
    /// Episodes per run.
    #[arg(long, default_value_t = 100)]
    pub episodes: usize,
    /// Base seed every run's seed is derived from.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Reproduce only this run (results go to OUT/run-K).
    #[arg(long, conflicts_with = "shard")]
    pub run: Option<usize>,
    /// Run only shard I of N: the runs r with r mod N = I, with the seeds they have in the
    /// whole experiment (results go to OUT/shard-I-of-N); `skillbus merge` combines the shards.
    #[arg(long, value_name = "I/N")]
    pub shard: Option<skillbus_experiments::Shard>,
    /// Worker threads (default: one per core).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Output folder for the CSVs and figures.
    #[arg(long, default_value = "out/experiment")]
    pub out: PathBuf,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// Which Pinball table, under which rules: shared by the Pinball experiments.
#[derive(Debug, Args)]
pub struct TableArgs {
    /// Pinball configuration file, or a built-in name (`hard-two` is the seed's second
    /// instance).
    #[arg(long, default_value = "simple")]
    pub config: String,
    #[arg(long, value_enum, default_value = "java")]
    pub rules: RulesArg,
}

impl TableArgs {
    fn load(&self) -> Result<(PinballConfig, Rules)> {
        let table = PinballConfig::resolve(&self.config)
            .with_context(|| format!("loading Pinball configuration {}", self.config))?;
        Ok((table, self.rules.into()))
    }
}

impl HarnessArgs {
    fn config(&self) -> HarnessConfig {
        HarnessConfig::new(self.runs, self.episodes)
            .base_seed(self.seed)
            .only_run(self.run)
            .shard(self.shard)
            .threads(self.threads)
            .progress(if self.quiet {
                Progress::Hidden
            } else {
                Progress::Auto
            })
    }

    fn out_dir(&self) -> PathBuf {
        match (self.run, self.shard) {
            (Some(k), _) => self.out.join(format!("run-{k}")),
            (None, Some(s)) => self.out.join(format!("shard-{}-of-{}", s.index, s.count)),
            (None, None) => self.out.clone(),
        }
    }
}

pub fn run(cmd: ExperimentCommand) -> Result<()> {
    match cmd {
        ExperimentCommand::PinballFlat(a) => flat::pinball_flat(a),
        ExperimentCommand::PinballChaining(a) => chaining::pinball_chaining(*a),
        ExperimentCommand::AbstractionAccuracy(a) => abstraction::abstraction_accuracy(a),
        ExperimentCommand::AbstractionConfidence(a) => abstraction::abstraction_confidence(a),
        ExperimentCommand::PlayroomSkill(a) => playroom_skill::playroom_skill(a),
        ExperimentCommand::Playroom(a) => playroom::playroom(*a),
        ExperimentCommand::Redroom(a) => redroom::redroom(*a),
        ExperimentCommand::PinballCst(a) => cst::pinball_cst(a),
        ExperimentCommand::PinballCstAgents(a) => cst_agents::pinball_cst_agents(*a),
    }
}

/// Prints a study's lines, then `wrote FILE` for every file it wrote.
fn report(lines: &[String], files: &[PathBuf]) {
    for l in lines {
        println!("{l}");
    }
    for p in files {
        println!("wrote {}", p.display());
    }
}

/// Writes the CSVs and learning curves of `result` into the harness's output folder, prints
/// the first/last-ten summary of every condition and the step rate; returns the folder and
/// the files written.
fn write_results(
    result: &ExperimentResult,
    harness: &HarnessArgs,
    elapsed: f64,
) -> Result<(PathBuf, Vec<PathBuf>)> {
    let dir = harness.out_dir();
    let files = skillbus_experiments::write_results(result, &dir)
        .with_context(|| format!("writing results to {}", dir.display()))?;
    for line in skillbus_experiments::summary_lines(result, harness.episodes, elapsed) {
        println!("{line}");
    }
    Ok((dir, files))
}
