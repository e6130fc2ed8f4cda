//! `skillbus abstraction …`: ask the selection service (`skillbus serve abstraction`) which
//! abstraction of a library fits some trajectories, and write Playroom sample trajectories to
//! try it with; the files are read and written by `skillbus_experiments::files`.
//!
//! Files are JSON: a trajectory file holds one `Trajectory` or an array of them (the bus's
//! serde form: `{"id", "source", "env", "states": [[…]], "actions": [{"Discrete": 3}, …],
//! "rewards": […], "terminal"}`); a library file holds an array of `Abstraction`s.

use std::path::PathBuf;
use std::time::Duration;

use anyhow::{Context, Result, bail};
use clap::{Args, Subcommand};
use skillbus_abstraction::table;
use skillbus_bus::msg::{LibrarySource, SampleCount, SelectionParams, SelectionSetup};
use skillbus_experiments::files::{read_abstractions, read_json_trajectories, write_json};
use skillbus_experiments::samples::{PlayroomSamples, target_named};
use skillbus_services::abstraction;
use skillbus_sim::playroom::SamplePolicy;

use super::BusArgs;
use super::sim::PolicyArg;

#[derive(Debug, Subcommand)]
pub enum AbstractionCommand {
    /// Rank a library on sample trajectories and print the table (BIC, posterior, choice).
    Select(SelectArgs),
    /// Write sample trajectories of one Playroom option target (seed §4.3) as JSON.
    Sample(SampleArgs),
}

#[derive(Debug, Args)]
#[command(group = clap::ArgGroup::new("lib").required(true).args(["env", "library"]))]
pub struct SelectArgs {
    /// Use the abstraction library of this env's spec (the service asks `sim/{env}/spec`).
    #[arg(long)]
    pub env: Option<String>,
    /// Use the abstractions in this JSON file (an array).
    #[arg(long, value_name = "FILE")]
    pub library: Option<PathBuf>,
    /// JSON files of trajectories (one trajectory or an array per file), in order.
    #[arg(long, value_name = "FILE", num_args = 1.., required = true)]
    pub trajectories: Vec<PathBuf>,
    /// State variables (default: the env's, or the first trajectory's).
    #[arg(long)]
    pub state_dim: Option<u32>,
    /// Primitive actions (default: the env's, or derived from the library and trajectories).
    #[arg(long)]
    pub actions: Option<u32>,
    #[arg(long, default_value_t = 0.95)]
    pub rho: f64,
    #[arg(long, default_value_t = 1e-4)]
    pub eta: f64,
    #[arg(long, default_value_t = 1.0)]
    pub gamma: f64,
    /// Order of the selection basis (seed §4.3: 2).
    #[arg(long, default_value_t = 2, conflicts_with = "declared_order")]
    pub order: u32,
    /// Select with each abstraction's declared order instead of --order.
    #[arg(long)]
    pub declared_order: bool,
    /// Prior weight of an abstraction, NAME=WEIGHT (repeatable; unlisted ones weigh 1).
    #[arg(long, value_name = "NAME=WEIGHT")]
    pub prior: Vec<String>,
    /// Seed of the random features' draws.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Sample size n of the likelihood and the BIC penalty: `samples` (m, the seed's Fig. 4.2
    /// as printed), `weight-sum` (Σρ̄) or `kish` ((Σρ̄)²/Σρ̄²).
    #[arg(long, default_value_t = SampleCount::default())]
    pub sample_count: SampleCount,
    /// Send the trajectories one by one in a session and print the choice after each.
    #[arg(long)]
    pub stream: bool,
    /// Print the reply as JSON instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Seconds to wait for each answer.
    #[arg(long, default_value_t = 10.0)]
    pub timeout: f64,
}

#[derive(Debug, Args)]
pub struct SampleArgs {
    /// The option target, EFFECTOR-OBJECT (e.g. hand-ball; the names of the pair abstractions).
    #[arg(long)]
    pub target: String,
    #[arg(long, value_enum, default_value = "optimal")]
    pub policy: PolicyArg,
    /// Number of trajectories.
    #[arg(long, default_value_t = 8)]
    pub count: usize,
    /// Step cap of each trajectory (the random policy's are cut there).
    #[arg(long, default_value_t = 1000)]
    pub max_steps: usize,
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Output file (JSON array).
    #[arg(long, value_name = "FILE")]
    pub out: PathBuf,
}

pub fn run(bus: &BusArgs, cmd: AbstractionCommand) -> Result<()> {
    match cmd {
        AbstractionCommand::Select(a) => select(bus, a),
        AbstractionCommand::Sample(a) => sample(a),
    }
}

fn parse_prior(items: &[String]) -> Result<Vec<(String, f64)>> {
    items
        .iter()
        .map(|s| {
            let (name, w) = s
                .split_once('=')
                .with_context(|| format!("--prior {s}: expected NAME=WEIGHT"))?;
            let w: f64 = w
                .parse()
                .with_context(|| format!("--prior {s}: {w} is not a number"))?;
            Ok((name.to_owned(), w))
        })
        .collect()
}

fn setup_of(a: &SelectArgs) -> Result<SelectionSetup> {
    let library = match (&a.env, &a.library) {
        (Some(env), None) => LibrarySource::Env(env.clone()),
        (None, Some(file)) => LibrarySource::Inline(read_abstractions(file)?),
        _ => bail!("give exactly one of --env and --library"),
    };
    Ok(SelectionSetup {
        library,
        state_dim: a.state_dim,
        num_actions: a.actions,
        params: SelectionParams {
            rho: a.rho,
            eta: a.eta,
            gamma: a.gamma,
            selection_order: (!a.declared_order).then_some(a.order),
            prior: parse_prior(&a.prior)?,
            seed: a.seed,
            sample_count: a.sample_count,
        },
    })
}

fn select(bus_args: &BusArgs, a: SelectArgs) -> Result<()> {
    let setup = setup_of(&a)?;
    let trajectories = read_json_trajectories(&a.trajectories)?;
    let timeout = Duration::try_from_secs_f64(a.timeout).context("--timeout")?;
    let bus = bus_args.open()?;
    bus.settle(timeout.min(Duration::from_secs(2)));
    let reply = abstraction::select(&bus, setup, &trajectories, timeout, a.stream, |r| {
        if !a.json {
            println!("{}", table::progress(r));
        }
    })?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&reply)?);
    } else {
        print!("{}", table::render(&reply));
    }
    bus.close()?;
    Ok(())
}

fn sample(a: SampleArgs) -> Result<()> {
    let policy: SamplePolicy = a.policy.into();
    let samples = PlayroomSamples {
        target: target_named(&a.target)?,
        policy,
        count: a.count,
        max_steps: a.max_steps,
        seed: a.seed,
    };
    let trajectories = samples.trajectories();
    write_json(&a.out, &trajectories)?;
    println!(
        "wrote {} {} trajectories of {} to {}",
        trajectories.len(),
        policy.name(),
        samples.target.name(),
        a.out.display()
    );
    Ok(())
}
