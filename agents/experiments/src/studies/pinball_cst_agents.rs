//! CST agents in Pinball (seed §5.3.1–5.3.2, Fig. 5.9): run k is a skill-chaining agent given
//! one option per node of demonstration pair k mod P's skill tree (options made by
//! `skillbus_cst::chaining_options`: demonstration-trained initiation sets considered
//! converged, policies by experience replay over the demonstrated transitions), beside skill
//! chaining from scratch and agents given pre-learned options.

use std::path::{Path, PathBuf};

use skillbus_chaining::{ChainingAgent, ChainingConfig};
use skillbus_cst::{CstOptionsConfig, Demonstration, chaining_options};
use skillbus_sim::pinball::{PinballConfig, Rules};
use skillbus_wire::Env;
use skillbus_wire::msg::{ActionSpace, Trajectory};

use super::Result;
use super::cst_segment::{PairTree, SegmentSettings, segment_pair};
use super::pinball_chaining::{ChainingRuns, GivenOptions, Which, table_env, write_tests};
use super::pinball_cst::DemoPairs;
use crate::{
    Condition, EpisodeRecord, ExperimentError, ExperimentResult, HarnessConfig, RunContext,
    splitmix64_mix,
};

/// The pinball-cst-agents experiment.
#[derive(Debug, Clone)]
pub struct PinballCstAgents {
    pub table: PinballConfig,
    pub rules: Rules,
    /// Every agent's settings (CST, chaining and given agents alike).
    pub chaining: ChainingConfig,
    pub demos: DemoPairs,
    /// How the pairs are segmented (its seed: the segmenter's resampling draws).
    pub settings: SegmentSettings,
    /// Passes of experience replay over each skill's demonstrated transitions.
    pub replay: u32,
    /// Q(s, a) of the CST options' every action before replay.
    pub option_initial_q: f64,
    /// Admit the CST options with the largest demonstrated return from one of their
    /// segments' starts instead of 0.
    pub value_from_demos: bool,
    /// Episodes of skill chaining that produce the given options.
    pub prelearn: usize,
    pub given_options: GivenOptions,
    /// Conditions beside the CST agents.
    pub conditions: Vec<Which>,
    pub harness: HarnessConfig,
}

impl PinballCstAgents {
    /// Segments and merges every pair (calling `on_pair` with its 1-based number and tree),
    /// then runs the CST agents and the other conditions.
    ///
    /// # Errors
    /// No pairs, a demonstration that cannot be read or segmented, a failed run.
    pub fn run(&self, on_pair: &mut dyn FnMut(usize, &PairTree)) -> Result<ExperimentResult> {
        if self.demos.pairs == 0 {
            return Err(ExperimentError::Invalid("no demonstration pairs".into()));
        }
        let (table, rules, cfg) = (&self.table, self.rules, self.chaining);
        let spec = table_env(table, rules, 0).spec().clone();
        let ActionSpace::Discrete { names } = &spec.actions else {
            return Err(ExperimentError::Invalid(
                "Pinball has discrete actions".into(),
            ));
        };
        let actions = names.len();
        let bounds: Vec<(f64, f64)> = spec.variables.iter().map(|v| (v.low, v.high)).collect();
        let mut trees: Vec<([Trajectory; 2], PairTree)> = Vec::new();
        for k in 0..self.demos.pairs {
            let pair = self.demos.load_pair(k)?;
            let t = segment_pair(&spec, &self.settings, [&pair[0], &pair[1]])?;
            on_pair(k + 1, &t);
            trees.push((pair, t));
        }
        let (trees, bounds) = (&trees, &bounds);
        let (replay, initial_q, from_demos) =
            (self.replay, self.option_initial_q, self.value_from_demos);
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
        let runs = ChainingRuns {
            table,
            rules,
            cfg,
            given_cfg: cfg,
            prelearn: self.prelearn,
            given_options: self.given_options,
            sample: None,
            trees: None,
            first_steps: None,
        };
        runs.run(&self.conditions, vec![cst], &self.harness)
    }

    /// `tests.csv`: CST > chaining, given > CST and CST > given over episodes 1–5, 1–10,
    /// 11–20, 41–50 and the last ten; returns the file and the lines to print.
    ///
    /// # Errors
    /// The file cannot be written.
    pub fn write_tests(
        &self,
        result: &ExperimentResult,
        dir: &Path,
    ) -> Result<(PathBuf, Vec<String>)> {
        let e = self.harness.episodes;
        let mut windows = vec![(0, 5.min(e)), (0, 10.min(e)), (10, 20), (40, 50)];
        if !windows.contains(&(e.saturating_sub(10), e)) {
            windows.push((e.saturating_sub(10), e));
        }
        let pairs = [("cst", "chaining"), ("given", "cst"), ("cst", "given")];
        write_tests(result, &pairs, &windows, dir)
    }
}
