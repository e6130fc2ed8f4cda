//! `skillbus experiment abstraction-accuracy` and `… abstraction-confidence`: the flags of the
//! selection experiments (seed §4.3, Fig. 4.5–4.7); the studies are
//! `skillbus_experiments::studies::abstraction_selection`.

use std::path::{Path, PathBuf};

use anyhow::Result;
use clap::Args;
use skillbus_abstraction::{DEFAULT_ETA, SampleCount};
use skillbus_experiments::Progress;

use super::super::sim::PolicyArg;
use skillbus_experiments::studies::abstraction_selection::{
    AccuracyStudy, ConfidenceStudy, Selection, abstraction_accuracy as accuracy,
    abstraction_confidence as confidence,
};

/// What both selection experiments share.
#[derive(Debug, Args)]
pub struct SelectionArgs {
    /// Independent runs per condition (the seed averages over 100).
    #[arg(long, default_value_t = 100)]
    pub runs: usize,
    /// Sample trajectories per run (the selection is scored after each).
    #[arg(long, default_value_t = 20)]
    pub trajectories: usize,
    /// Base seed every run's seed is derived from.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Worker threads (default: one per core).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Output folder (default: out/<experiment>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Sample policies.
    #[arg(
        long,
        value_enum,
        value_delimiter = ',',
        default_value = "optimal,random"
    )]
    pub policies: Vec<PolicyArg>,
    /// Step cap of one sample trajectory; a random-policy trajectory still short of its target
    /// then ends there (an optimal one never needs more than 42 steps).
    #[arg(long, default_value_t = 10_000)]
    pub max_steps: usize,
    /// Regularisation η of w = (A + ηI)⁻¹b (seed §4.2.2).
    #[arg(long, default_value_t = DEFAULT_ETA)]
    pub eta: f64,
    /// Leave these abstractions out of the library (e.g. `null,random`, to see what they do
    /// to the selection).
    #[arg(long, value_delimiter = ',')]
    pub exclude: Vec<String>,
    /// Sample sizes n of the likelihood and the BIC penalty to compare: `samples` (m, the seed's
    /// Fig. 4.2 as printed), `weight-sum` (Σρ̄), `kish` ((Σρ̄)²/Σρ̄²). Every other condition is
    /// run once per count, on the same trajectories.
    #[arg(long, value_delimiter = ',', default_value = "kish")]
    pub sample_counts: Vec<SampleCount>,
}

impl SelectionArgs {
    /// The study settings, writing into `out/<experiment>` unless `--out` says otherwise.
    fn selection(&self, experiment: &str) -> Selection {
        Selection {
            runs: self.runs,
            trajectories: self.trajectories,
            seed: self.seed,
            threads: self.threads,
            progress: if self.quiet {
                Progress::Hidden
            } else {
                Progress::Auto
            },
            out: self
                .out
                .clone()
                .unwrap_or_else(|| Path::new("out").join(experiment)),
            policies: self.policies.iter().map(|&p| p.into()).collect(),
            max_steps: self.max_steps,
            eta: self.eta,
            exclude: self.exclude.clone(),
            sample_counts: self.sample_counts.clone(),
        }
    }
}

#[derive(Debug, Args)]
pub struct AccuracyArgs {
    #[command(flatten)]
    pub common: SelectionArgs,
    /// The ρ values of the ρ sweep (Fig. 4.5), at order `--order`.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "0.5,0.8,0.9,0.95,0.99,1.0"
    )]
    pub rhos: Vec<f64>,
    /// The basis orders of the order sweep (Fig. 4.6), at ρ = `--rho`.
    #[arg(long, value_delimiter = ',', default_value = "1,2,3,4,5")]
    pub orders: Vec<u32>,
    /// ρ of the order sweep.
    #[arg(long, default_value_t = 0.95)]
    pub rho: f64,
    /// Basis order of the ρ sweep.
    #[arg(long, default_value_t = 2)]
    pub order: u32,
}

#[derive(Debug, Args)]
pub struct ConfidenceArgs {
    #[command(flatten)]
    pub common: SelectionArgs,
    #[arg(long, default_value_t = 0.95)]
    pub rho: f64,
    /// Selection basis order.
    #[arg(long, default_value_t = 2)]
    pub order: u32,
}

pub fn abstraction_accuracy(a: AccuracyArgs) -> Result<()> {
    let study = AccuracyStudy {
        common: a.common.selection("abstraction-accuracy"),
        rhos: a.rhos,
        orders: a.orders,
        rho: a.rho,
        order: a.order,
    };
    for l in accuracy(&study)? {
        println!("{l}");
    }
    Ok(())
}

pub fn abstraction_confidence(a: ConfidenceArgs) -> Result<()> {
    let study = ConfidenceStudy {
        common: a.common.selection("abstraction-confidence"),
        rho: a.rho,
        order: a.order,
    };
    for l in confidence(&study)? {
        println!("{l}");
    }
    Ok(())
}
