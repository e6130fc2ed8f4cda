//! `skillbus experiment pinball-chaining`: the flags of flat, skill-chaining and given-options
//! agents side by side on Pinball (seed §3.4, Fig. 3.4–3.7); the study is
//! `skillbus_experiments::studies::pinball_chaining`.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::Result;
use clap::{Args, ValueEnum};
use skillbus_experiments::studies::pinball_chaining::{GivenOptions, PinballChaining, Which};

use super::super::chaining_args::{ChainingArgs, with_file};
use super::{HarnessArgs, TableArgs, report, write_results};

/// Which of a chaining run's options the given condition gets.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum GivenOptionsArg {
    /// Those whose initiation sets have converged: the skills the run announced.
    Converged,
    /// Every option, also those still gestating or learning their sets.
    All,
}

impl From<GivenOptionsArg> for GivenOptions {
    fn from(a: GivenOptionsArg) -> GivenOptions {
        match a {
            GivenOptionsArg::Converged => GivenOptions::Converged,
            GivenOptionsArg::All => GivenOptions::All,
        }
    }
}

/// The experiment's conditions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum WhichArg {
    Flat,
    Chaining,
    Given,
}

impl From<WhichArg> for Which {
    fn from(a: WhichArg) -> Which {
        match a {
            WhichArg::Flat => Which::Flat,
            WhichArg::Chaining => Which::Chaining,
            WhichArg::Given => Which::Given,
        }
    }
}

#[derive(Debug, Args)]
pub struct PinballChainingArgs {
    #[command(flatten)]
    pub harness: HarnessArgs,
    #[command(flatten)]
    pub table: TableArgs,
    #[command(flatten)]
    pub chaining: ChainingArgs,
    /// Episodes of skill chaining that produce the given options.
    #[arg(long, default_value_t = 250)]
    pub prelearn: usize,
    /// Which of the pre-learned options the given agents get.
    #[arg(long, value_enum, default_value = "converged")]
    pub given_options: GivenOptionsArg,
    /// Settings of the agents given options only, a TOML file in the `--chaining-config`
    /// format over the chaining agents' settings: e.g. `[option] end_outside = true` runs
    /// the same trees under another execution rule.
    #[arg(long, value_name = "FILE")]
    pub given_config: Option<PathBuf>,
    /// Conditions to run.
    #[arg(
        long,
        value_enum,
        value_delimiter = ',',
        default_value = "flat,chaining,given"
    )]
    pub conditions: Vec<WhichArg>,
}

pub fn pinball_chaining(a: PinballChainingArgs) -> Result<()> {
    let (table, rules) = a.table.load()?;
    let chaining = a.chaining.config()?;
    let given = match &a.given_config {
        Some(path) => with_file(chaining, path)?,
        None => chaining,
    };
    let study = PinballChaining {
        table,
        rules,
        chaining,
        given,
        prelearn: a.prelearn,
        given_options: a.given_options.into(),
        conditions: a.conditions.iter().map(|&w| w.into()).collect(),
        harness: a.harness.config(),
    };
    let started = Instant::now();
    let mut outcome = study.run()?;
    let elapsed = started.elapsed().as_secs_f64();
    let (dir, mut files) = write_results(&outcome.result, &a.harness, elapsed)?;
    let (extra, mut lines) = study.write_extras(&mut outcome, &dir)?;
    files.extend(extra);
    lines.push(format!("wall time {elapsed:.1} s"));
    report(&lines, &files);
    Ok(())
}
