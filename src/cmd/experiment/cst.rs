//! `skillbus experiment pinball-cst`: the flags of CST on the Pinball demonstration pairs (seed
//! §5.3.1, Fig. 5.7–5.8) and of the pairs' segmentation (shared with `pinball-cst-agents`); the
//! study is `skillbus_experiments::studies::pinball_cst`.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use skillbus_bus::msg::NoisePriorReading;
use skillbus_experiments::studies::cst_segment::{SegmentSettings, Targets};
use skillbus_experiments::studies::pinball_cst::{DemoPairs, PairReport, PinballCst};

use super::{TableArgs, report};

#[derive(Debug, Args)]
pub struct PinballCstArgs {
    #[command(flatten)]
    pub table: TableArgs,
    #[command(flatten)]
    pub demos: DemoArgs,
    /// Seed of the segmenter's resampling draws.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Output folder.
    #[arg(long, default_value = "out/pinball-cst")]
    pub out: PathBuf,
}

/// The demonstration pairs and how they are segmented (shared with `pinball-cst-agents`).
#[derive(Debug, Args)]
pub struct DemoArgs {
    /// Folder of the demonstrations (`skillbus demo pinball`): pair K is
    /// `demo-s0-K.cbor`, `demo-s1-K.cbor`.
    #[arg(long, default_value = "tests/fixtures/pinball-demos")]
    pub demos: PathBuf,
    /// Demonstration pairs to use.
    #[arg(long, default_value_t = 5)]
    pub pairs: usize,
    /// The segmenter's regression targets: `traces` (Fig. 5.4's online traces) or `returns`
    /// (exact returns to the end, eq. 5.5).
    #[arg(long, default_value = "traces")]
    pub targets: Targets,
    /// k, the expected skill length in steps.
    #[arg(long, default_value_t = SegmentSettings::default().expected_length)]
    pub expected_length: f64,
    /// σ_v², the expected noise variance of the noise prior (seed §5.3: 15²).
    #[arg(long, default_value_t = SegmentSettings::default().sigma_v2)]
    pub sigma_v2: f64,
    /// β_v, the noise prior's sharpness (seed §5.3: 10⁻⁴; closer to 0 is flatter).
    #[arg(long, default_value_t = SegmentSettings::default().beta_v)]
    pub beta_v: f64,
    /// How σ_v² and β_v become σ² ~ InvGamma(v/2, u/2): `mode` (σ_v² its mode, v = β_v/σ_v²)
    /// or `literal` (footnote 2 as printed: v = β_v/σ_v² − 1 ≈ −1, improper; on these
    /// demonstrations every step becomes its own segment).
    #[arg(long, default_value = "mode")]
    pub noise_prior: NoisePriorReading,
    /// δ of the weight prior w ~ N(0, σ²δ²I). The seed's 10⁻⁴ read as D's diagonal is 100;
    /// that puts a prior sd of 1500 on the constant weight, and a segment reaching the goal
    /// (returns ≈ +10 000) pays for it, so the goal step splits off as its own one-step
    /// segment that merges with nothing. 1000 makes the offset free.
    #[arg(long, default_value_t = 1000.0)]
    pub delta: f64,
    /// Segment the second trajectory of a pair without the alignment bias.
    #[arg(long)]
    pub no_alignment: bool,
}

impl DemoArgs {
    /// The segmentation settings, with resampling seed `seed`.
    pub fn settings(&self, seed: u64) -> SegmentSettings {
        SegmentSettings {
            targets: self.targets,
            expected_length: self.expected_length,
            delta: self.delta,
            alignment_variance: (!self.no_alignment).then_some(0.5 * 0.5),
            sigma_v2: self.sigma_v2,
            beta_v: self.beta_v,
            noise_prior: self.noise_prior,
            seed,
            ..SegmentSettings::default()
        }
    }

    /// The demonstration pairs the flags name.
    pub fn pairs(&self) -> DemoPairs {
        DemoPairs {
            dir: self.demos.clone(),
            pairs: self.pairs,
        }
    }
}

pub fn pinball_cst(a: PinballCstArgs) -> Result<()> {
    let (table, rules) = a.table.load()?;
    let study = PinballCst {
        table,
        rules,
        demos: a.demos.pairs(),
        settings: a.demos.settings(a.seed),
        seed: a.seed,
        out: a.out,
    };
    let files = study.run(&mut |r: &PairReport<'_>| println!("{}", r.line()))?;
    report(&[], &files);
    Ok(())
}
