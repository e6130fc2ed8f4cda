//! `skillbus demo …`: the flags of demonstration trajectories from a planner (seed §5.3's
//! expert, `skillbus_experiments::studies::demo_pinball`), a line per demonstration.

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::{Args, Subcommand};
use skillbus_demo::{DemoConfig, PlannerConfig};
use skillbus_experiments::studies::demo_pinball::{DEMO_HEADER, PinballDemos, demo_line};
use skillbus_sim::pinball::PinballConfig;

use super::sim::RulesArg;

#[derive(Debug, Subcommand)]
pub enum DemoCommand {
    /// Solution trajectories on a Pinball table from every start point, by a cross-entropy
    /// planner over the simulator (model-predictive, replanning every decision).
    Pinball(PinballDemoArgs),
    /// A scripted sequence of the Red Room robot's innate controllers (seed §6.1), written as
    /// the trajectory (CBOR + CSV with the controller of every step), controllers.csv and a
    /// figure of the room with the path and the room's state changes.
    Redroom(RedroomDemoArgs),
}

#[derive(Debug, Args)]
pub struct RedroomDemoArgs {
    /// A built-in task (1 or 2) or a room description file (TOML).
    #[arg(long, default_value = "1")]
    pub task: String,
    /// Features to visit in order, comma-separated; each is manipulated by its type, and a
    /// door's entrance is taken when a target lies behind it.
    #[arg(long, value_delimiter = ',', default_value = "button,handle,switch")]
    pub sequence: Vec<String>,
    /// Seed of the start pose and of the episode's noise.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Multiplies the default sensor and actuation noise (0 for none).
    #[arg(long, default_value_t = 1.0)]
    pub noise: f64,
    /// Output folder.
    #[arg(long, default_value = "out/demo-redroom")]
    pub out: PathBuf,
}

#[derive(Debug, Args)]
pub struct PinballDemoArgs {
    /// Pinball configuration file, or a built-in name (`hard-two` is the seed's instance with
    /// two start points, Fig. 5.6).
    #[arg(long, default_value = "hard-two")]
    pub config: String,
    #[arg(long, value_enum, default_value = "java")]
    pub rules: RulesArg,
    /// Demonstrations from each start point.
    #[arg(long, default_value_t = 5)]
    pub per_start: usize,
    /// Seed: the demonstrations are a function of it.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Step budget of a demonstration.
    #[arg(long, default_value_t = 2_000)]
    pub max_steps: u64,
    /// Plans sampled per planner iteration.
    #[arg(long, default_value_t = PlannerConfig::default().population)]
    pub population: usize,
    /// Cross-entropy iterations per decision.
    #[arg(long, default_value_t = PlannerConfig::default().iterations)]
    pub iterations: usize,
    /// Decisions per plan (horizon = blocks × repeat steps).
    #[arg(long, default_value_t = PlannerConfig::default().blocks)]
    pub blocks: usize,
    /// Steps each decision is held for.
    #[arg(long, default_value_t = PlannerConfig::default().repeat)]
    pub repeat: usize,
    /// Output folder.
    #[arg(long, default_value = "out/demo")]
    pub out: PathBuf,
}

pub fn run(cmd: DemoCommand) -> Result<()> {
    match cmd {
        DemoCommand::Pinball(a) => pinball(&a),
        DemoCommand::Redroom(a) => redroom(&a),
    }
}

fn redroom(a: &RedroomDemoArgs) -> Result<()> {
    let room = skillbus_sim::redroom::load(&a.task)?;
    let demo = skillbus_experiments::studies::redroom_demo::RedRoomDemo {
        room,
        sequence: a.sequence.clone(),
        seed: a.seed,
        noise: a.noise,
    };
    for line in demo.run(&a.out)?.lines {
        println!("{line}");
    }
    Ok(())
}

fn pinball(a: &PinballDemoArgs) -> Result<()> {
    let table = PinballConfig::resolve(&a.config)
        .with_context(|| format!("loading Pinball configuration {}", a.config))?;
    let config = DemoConfig {
        planner: PlannerConfig {
            population: a.population,
            elites: PlannerConfig::default().elites.min(a.population),
            iterations: a.iterations,
            blocks: a.blocks,
            repeat: a.repeat,
            ..PlannerConfig::default()
        },
        max_steps: a.max_steps,
        ..DemoConfig::default()
    };
    let study = PinballDemos {
        table,
        rules: a.rules.into(),
        config,
        per_start: a.per_start,
        seed: a.seed,
        out: a.out.clone(),
    };
    println!("{DEMO_HEADER}");
    let written = study.run(&mut |e, d, wall| println!("{}", demo_line(e, d, wall)))?;
    println!("{}", written.line());
    for p in written.files {
        println!("wrote {}", p.display());
    }
    Ok(())
}
