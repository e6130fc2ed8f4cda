//! `skillbus experiment redroom`: the flags of the Red Room experiment (seed §6.2, Fig. 6.4–6.6,
//! Table 6.1); the study is `skillbus_experiments::studies::redroom`.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::Result;
use clap::Args;
use skillbus_experiments::studies::redroom::{RedRoomStudy, seed_cst_params};
use skillbus_experiments::studies::redroom_output::write;
use skillbus_sim::redroom::{self, RedRoom, RedRoomOptions};
use skillbus_wire::Env;

#[derive(Debug, Args)]
pub struct RedroomArgs {
    /// Runs per condition (the seed: 8).
    #[arg(long, default_value_t = 8)]
    pub runs: usize,
    /// Learning episodes of task 1.
    #[arg(long, default_value_t = 10)]
    pub episodes: usize,
    /// Demonstrations of the learned solution given to CST (the seed: 5).
    #[arg(long, default_value_t = 5)]
    pub demos: usize,
    /// Task 1 and task 2: built-in names or room files.
    #[arg(long, default_value = "task1")]
    pub task1: String,
    #[arg(long, default_value = "task2")]
    pub task2: String,
    /// CST's σ_v² in squared seconds of return; default: the seed's σ_v = 60² read in control
    /// steps (60 steps = 6 s at 10 Hz, so σ_v² = 36 s²).
    #[arg(long, default_value_t = 36.0)]
    pub sigma_v2: f64,
    /// CST's merge σ_v² in squared seconds; default: the seed's 500² in steps (50 s)².
    #[arg(long, default_value_t = 2500.0)]
    pub merge_sigma_v2: f64,
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    #[arg(long, default_value_t = 2)]
    pub threads: usize,
    /// Output folder.
    #[arg(long, default_value = "out/redroom")]
    pub out: PathBuf,
}

pub fn redroom(a: RedroomArgs) -> Result<()> {
    let started = Instant::now();
    let task1 = redroom::load(&a.task1)?;
    let task2 = redroom::load(&a.task2)?;
    let geometry = RedRoom::new(task1.clone(), RedRoomOptions::default())
        .spec()
        .geometry
        .clone()
        .unwrap_or_default();
    let base = seed_cst_params();
    let study = RedRoomStudy {
        task1,
        task2,
        runs: a.runs,
        episodes: a.episodes,
        demos: a.demos,
        seed: a.seed,
        cst: skillbus_wire::msg::SegmentParams {
            noise_variance: a.sigma_v2,
            merge_prior: base.merge_prior.map(|(_, b, d)| (a.merge_sigma_v2, b, d)),
            ..base
        },
        threads: a.threads,
    };
    let result = study.run()?;
    let (_, lines) = write(&result, geometry, &a.out)?;
    for l in lines {
        println!("{l}");
    }
    println!("finished in {:.1} s", started.elapsed().as_secs_f64());
    Ok(())
}
