//! `skillbus experiment pinball-cst-agents`: learning curves of CST agents, skill-chaining
//! agents from scratch and agents given pre-learned options on the Pinball table of the
//! demonstrations (seed §5.3.2, Fig. 5.9), with Welch tests between them.
//!
//! Each demonstration pair is segmented and merged into a skill tree as `pinball-cst` does;
//! run k of the CST condition uses tree k mod pairs (the seed's 20 runs per tree), its options
//! made by `skillbus_cst::chaining_options` (demonstration-trained initiation sets considered
//! converged, policies initialised by experience replay) and given to a skill-chaining agent
//! that keeps chaining. The chaining and given conditions are those of `pinball-chaining`.

use std::time::Instant;

use anyhow::Result;
use clap::Args;
use skillbus_experiments::studies::pinball_cst_agents::PinballCstAgents;

use super::super::chaining_args::ChainingArgs;
use super::chaining::{GivenOptionsArg, WhichArg};
use super::cst::DemoArgs;
use super::{HarnessArgs, TableArgs, report, write_results};

#[derive(Debug, Args)]
pub struct PinballCstAgentsArgs {
    #[command(flatten)]
    pub harness: HarnessArgs,
    #[command(flatten)]
    pub table: TableArgs,
    #[command(flatten)]
    pub chaining: ChainingArgs,
    #[command(flatten)]
    pub demos: DemoArgs,
    /// Seed of the segmenter's resampling draws.
    #[arg(long, default_value_t = 1)]
    pub segment_seed: u64,
    /// Passes of experience replay over each skill's demonstrated transitions.
    #[arg(long, default_value_t = 10)]
    pub replay: u32,
    /// Q(s, a) of the CST options' every action before replay.
    #[arg(long, default_value_t = 0.0)]
    pub option_initial_q: f64,
    /// Admit the CST options with the largest demonstrated return from one of their segments'
    /// starts (≈ +9800) instead of 0.
    #[arg(long)]
    pub value_from_demos: bool,
    /// Episodes of skill chaining that produce the given options.
    #[arg(long, default_value_t = 250)]
    pub prelearn: usize,
    /// Which of the pre-learned options the given agents get.
    #[arg(long, value_enum, default_value = "converged")]
    pub given_options: GivenOptionsArg,
    /// Conditions beside the CST agents.
    #[arg(
        long,
        value_enum,
        value_delimiter = ',',
        default_value = "chaining,given"
    )]
    pub conditions: Vec<WhichArg>,
}

pub fn pinball_cst_agents(a: PinballCstAgentsArgs) -> Result<()> {
    let (table, rules) = a.table.load()?;
    let study = PinballCstAgents {
        table,
        rules,
        chaining: a.chaining.config()?,
        demos: a.demos.pairs(),
        settings: a.demos.settings(a.segment_seed),
        replay: a.replay,
        option_initial_q: a.option_initial_q,
        value_from_demos: a.value_from_demos,
        prelearn: a.prelearn,
        given_options: a.given_options.into(),
        conditions: a.conditions.iter().map(|&w| w.into()).collect(),
        harness: a.harness.config(),
    };
    let started = Instant::now();
    let result = study.run(&mut |k, t| {
        println!(
            "pair {k}: {} skills in the tree ({} roots)",
            t.tree.nodes().len(),
            t.tree.roots().len()
        );
    })?;
    let elapsed = started.elapsed().as_secs_f64();
    let (dir, mut files) = write_results(&result, &a.harness, elapsed)?;
    let (tests, mut lines) = study.write_tests(&result, &dir)?;
    files.push(tests);
    lines.push(format!("wall time {elapsed:.1} s"));
    report(&lines, &files);
    Ok(())
}
