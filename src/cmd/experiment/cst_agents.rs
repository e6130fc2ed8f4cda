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

use anyhow::{Result, bail};
use clap::Args;
use skillbus_bus::Env;
use skillbus_bus::msg::{ActionSpace, Trajectory};
use skillbus_chaining::ChainingAgent;
use skillbus_cst::{CstOptionsConfig, Demonstration, chaining_options};
use skillbus_experiments::{Condition, EpisodeRecord, RunContext, splitmix64_mix};

use super::super::chaining_args::ChainingArgs;
use super::chaining::{ChainingRuns, GivenOptions, Which, table_env, write_tests};
use super::cst::DemoArgs;
use super::{HarnessArgs, TableArgs, write_results};
use skillbus_experiments::studies::cst_segment::{PairTree, segment_pair};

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
    pub given_options: GivenOptions,
    /// Conditions beside the CST agents.
    #[arg(
        long,
        value_enum,
        value_delimiter = ',',
        default_value = "chaining,given"
    )]
    pub conditions: Vec<Which>,
}

pub fn pinball_cst_agents(a: PinballCstAgentsArgs) -> Result<()> {
    let (table, rules) = a.table.load()?;
    let cfg = a.chaining.config()?;
    if a.demos.pairs == 0 {
        bail!("no demonstration pairs");
    }
    let spec = table_env(&table, rules, 0).spec().clone();
    let ActionSpace::Discrete { names } = &spec.actions else {
        bail!("Pinball has discrete actions");
    };
    let actions = names.len();
    let bounds: Vec<(f64, f64)> = spec.variables.iter().map(|v| (v.low, v.high)).collect();
    let settings = a.demos.settings(a.segment_seed);
    let mut trees: Vec<([Trajectory; 2], PairTree)> = Vec::new();
    for k in 0..a.demos.pairs {
        let pair = a.demos.pairs().load_pair(k)?;
        let t = segment_pair(&spec, &settings, [&pair[0], &pair[1]])?;
        println!(
            "pair {}: {} skills in the tree ({} roots)",
            k + 1,
            t.tree.nodes().len(),
            t.tree.roots().len()
        );
        trees.push((pair, t));
    }
    let (trees, table, bounds) = (&trees, &table, &bounds);
    let (replay, initial_q, from_demos) = (a.replay, a.option_initial_q, a.value_from_demos);
    let cst = Condition::from_fn(
        "cst",
        move |ctx: RunContext, emit: &mut dyn FnMut(EpisodeRecord)| -> Result<()> {
            let k = ctx.run % trees.len();
            let (pair, t) = &trees[k];
            let demos: Vec<Demonstration<'_>> = (0..2)
                .map(|c| Demonstration {
                    trajectory: &pair[c],
                    segments: &t.chains[c],
                })
                .collect();
            let mut options = CstOptionsConfig::new(cfg, bounds.clone(), actions);
            options.replay_passes = replay;
            options.initial_q = initial_q;
            options.id_prefix = format!("cst{}-", k + 1);
            options.seed = ctx.seed;
            options.value_from_returns = from_demos;
            let learned = chaining_options(&t.tree, &demos, &options)?.into_learned()?;
            let seed = splitmix64_mix(ctx.seed ^ 0x6373_745f_6167_656e);
            let mut env = table_env(table, rules, seed);
            let mut agent = ChainingAgent::with_options(env.spec(), cfg, seed, learned)?;
            for _ in 0..ctx.episodes {
                emit(agent.episode(&mut env, None, false)?.record);
            }
            Ok(())
        },
    );
    let started = Instant::now();
    let runs = ChainingRuns {
        table,
        rules,
        cfg,
        given_cfg: cfg,
        prelearn: a.prelearn,
        given_options: a.given_options,
        sample: None,
        trees: None,
        first_steps: None,
    };
    let result = runs.run(&a.conditions, vec![cst], &a.harness)?;
    let elapsed = started.elapsed().as_secs_f64();
    let (dir, mut files) = write_results(&result, &a.harness, elapsed)?;
    let e = a.harness.episodes;
    let mut windows = vec![(0, 5.min(e)), (0, 10.min(e)), (10, 20), (40, 50)];
    if !windows.contains(&(e.saturating_sub(10), e)) {
        windows.push((e.saturating_sub(10), e));
    }
    let pairs = [("cst", "chaining"), ("given", "cst"), ("cst", "given")];
    files.push(write_tests(&result, &pairs, &windows, &dir)?);
    println!("wall time {elapsed:.1} s");
    for p in files {
        println!("wrote {}", p.display());
    }
    Ok(())
}
