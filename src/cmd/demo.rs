//! `skillbus demo …`: demonstration trajectories from a planner (seed §5.3's expert), written
//! as CBOR `Trajectory` files, one CSV of every step, a summary CSV and figures.

use std::fmt::Write as _;
use std::fs;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result};
use clap::{Args, Subcommand};
use skillbus_bus::codec;
use skillbus_bus::msg::Geometry;
use skillbus_dashboards::figures::{Corner, TrajectoryFigure, save};
use skillbus_demo::{DemoConfig, Demonstration, PinballDemonstrator, PlannerConfig};
use skillbus_experiments::trajectory_csv;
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
    let geometry = table.geometry();
    let starts = table.starts().len();
    let demonstrator = PinballDemonstrator::new(table, a.rules.into(), config)?;
    fs::create_dir_all(&a.out).with_context(|| format!("creating {}", a.out.display()))?;
    let mut demos = Vec::new();
    let mut walls = Vec::new();
    println!("episode  start  steps   return  goal  seconds");
    for index in 0..a.per_start {
        for start in 0..starts {
            let t0 = Instant::now();
            let d = demonstrator.demonstrate(start, index, a.seed)?;
            let wall = t0.elapsed().as_secs_f64();
            println!(
                "{:>7}  {:>5}  {:>5}  {:>7}  {:>4}  {wall:>7.2}",
                demos.len(),
                start,
                d.steps(),
                d.total_return(),
                if d.reached_goal() { "yes" } else { "no" },
            );
            demos.push(d);
            walls.push(wall);
        }
    }
    let mut files = Vec::new();
    for d in &demos {
        let path = a.out.join(format!("{}.cbor", d.trajectory.id));
        fs::write(&path, codec::encode(&d.trajectory)?)
            .with_context(|| format!("writing {}", path.display()))?;
        files.push(path);
    }
    let trajectories: Vec<_> = demos.iter().map(|d| d.trajectory.clone()).collect();
    let csv = trajectory_csv::write(&trajectories, &["x", "y", "xdot", "ydot"]);
    files.push(write(&a.out.join("trajectories.csv"), &csv)?);
    files.push(write(
        &a.out.join("demos.csv"),
        &summary_csv(&demos, &walls),
    )?);
    files.extend(figures(&demos, &geometry, starts, &a.out)?);
    let total: f64 = walls.iter().sum();
    println!(
        "{} demonstrations in {total:.1} s ({:.2} s each)",
        demos.len(),
        total / demos.len().max(1) as f64
    );
    for p in files {
        println!("wrote {}", p.display());
    }
    Ok(())
}

fn write(path: &Path, text: &str) -> Result<PathBuf> {
    fs::write(path, text).with_context(|| format!("writing {}", path.display()))?;
    Ok(path.to_owned())
}

fn summary_csv(demos: &[Demonstration], walls: &[f64]) -> String {
    let mut s = String::from("episode,id,start,index,steps,return,goal,wall_seconds\n");
    for (e, (d, w)) in demos.iter().zip(walls).enumerate() {
        let _ = writeln!(
            s,
            "{e},{},{},{},{},{},{},{w:.3}",
            d.trajectory.id,
            d.start,
            d.index,
            d.steps(),
            d.total_return(),
            d.reached_goal()
        );
    }
    s
}

/// The (x, y) path of a demonstration.
fn path(d: &Demonstration) -> Vec<[f64; 2]> {
    d.trajectory
        .states
        .iter()
        .filter_map(|s| Some([*s.first()?, *s.get(1)?]))
        .collect()
}

/// `demos.png` (every demonstration, coloured by start point) and `pair-K.png` per pair.
fn figures(
    demos: &[Demonstration],
    geometry: &Geometry,
    starts: usize,
    dir: &Path,
) -> Result<Vec<PathBuf>> {
    let label = |d: &Demonstration| format!("from start {}", d.start + 1);
    let all = demos.iter().map(|d| (label(d), path(d))).collect();
    let fig = TrajectoryFigure::new(geometry.clone(), all)
        .title(format!("{} planner demonstrations", demos.len()))
        .legend(Corner::UpperRight);
    let mut files = vec![dir.join("demos.png")];
    save(&fig, &files[0], (800, 800))?;
    for (k, pair) in demos.chunks(starts.max(1)).enumerate() {
        let segments = pair.iter().map(|d| (label(d), path(d))).collect();
        let steps: Vec<String> = pair.iter().map(|d| d.steps().to_string()).collect();
        let fig = TrajectoryFigure::new(geometry.clone(), segments)
            .title(format!(
                "Demonstration pair {} ({} steps)",
                k + 1,
                steps.join(" + ")
            ))
            .legend(Corner::UpperRight);
        let path = dir.join(format!("pair-{}.png", k + 1));
        save(&fig, &path, (800, 800))?;
        files.push(path);
    }
    Ok(files)
}
