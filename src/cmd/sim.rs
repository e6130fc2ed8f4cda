//! `skillbus sim …`: serve a simulator on the bus until Ctrl-C/SIGTERM; the simulators' value
//! flags (rules, sample policies) other commands share.

use anyhow::{Context, Result};
use clap::{Args, Subcommand, ValueEnum};
use skillbus_bus::env::serve_until;
use skillbus_bus::{Env, Name};
use skillbus_sim::pinball::{Pinball, PinballConfig, PinballOptions, Rules};
use skillbus_sim::playroom::{Playroom, PlayroomOptions, SamplePolicy};

use super::BusArgs;

#[derive(Debug, Subcommand)]
pub enum SimCommand {
    /// The Pinball domain (seed §3.3) with the reference physics.
    Pinball(PinballArgs),
    /// The Continuous Playroom (seed §4.2), with its 17-abstraction library in the spec.
    Playroom(PlayroomArgs),
    /// The Red Room (seed §6.1) on rapier2d: a differential-drive robot with one arm endpoint,
    /// objects actuated by contact, ray-cast perception, and its abstraction library in the spec.
    Redroom(RedroomArgs),
}

#[derive(Debug, Args)]
pub struct RedroomArgs {
    /// A built-in task (1 or 2) or a room description file (TOML; format in
    /// sim/data/redroom/task1.toml).
    #[arg(long, default_value = "1")]
    pub task: String,
    /// Name of the environment on the bus.
    #[arg(long, default_value = "redroom")]
    pub name: String,
    /// Seed of the start RNG used by resets without a seed.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Multiplies the default sensor and actuation noise (0 for none).
    #[arg(long, default_value_t = 1.0)]
    pub noise: f64,
    /// Control rate, Hz.
    #[arg(long, default_value_t = 10.0)]
    pub hz: f64,
    /// Episode step cap (default: 30 simulated minutes).
    #[arg(long)]
    pub max_steps: Option<u64>,
    #[command(flatten)]
    pub slots: SlotsArgs,
}

/// How many environments one simulator process serves.
#[derive(Debug, Clone, Copy, Args)]
pub struct SlotsArgs {
    /// Serve N independent environments (slots 0..N) stepped together on `sim/{env}/batch`, as a
    /// vector environment; slot k's resets without a seed use seed + k. With N > 1 the single
    /// `reset`/`step` protocol is not served.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=65536))]
    pub envs: u32,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum RulesArg {
    /// Konidaris's Java rules: velocity clip ±1, bounds zero the velocity, random start.
    Java,
    /// RLPy's rules: clip ±2, bounds keep the velocity, first start.
    Rlpy,
}

#[derive(Debug, Args)]
pub struct PinballArgs {
    /// Configuration file, or a built-in name: simple, hard, hard-two, medium, box, empty.
    #[arg(long, default_value = "simple")]
    pub config: String,
    /// Name of the environment on the bus.
    #[arg(long, default_value = "pinball")]
    pub name: String,
    #[arg(long, value_enum, default_value = "java")]
    pub rules: RulesArg,
    /// Seed of the start-state RNG used by resets without a seed.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Episode step cap (episodes end truncated after this many steps).
    #[arg(long)]
    pub max_steps: Option<u64>,
    #[command(flatten)]
    pub slots: SlotsArgs,
}

#[derive(Debug, Args)]
pub struct PlayroomArgs {
    /// Name of the environment on the bus.
    #[arg(long, default_value = "playroom")]
    pub name: String,
    /// Seed of the layout RNG used by resets without a seed.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Episode step cap (episodes end truncated after this many steps).
    #[arg(long)]
    pub max_steps: Option<u64>,
    #[command(flatten)]
    pub slots: SlotsArgs,
}

/// The policy of Playroom sample trajectories.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum PolicyArg {
    Optimal,
    Random,
}

impl From<PolicyArg> for SamplePolicy {
    fn from(p: PolicyArg) -> SamplePolicy {
        match p {
            PolicyArg::Optimal => SamplePolicy::Optimal,
            PolicyArg::Random => SamplePolicy::Random,
        }
    }
}

impl From<RulesArg> for Rules {
    fn from(r: RulesArg) -> Rules {
        match r {
            RulesArg::Java => Rules::Java,
            RulesArg::Rlpy => Rules::Rlpy,
        }
    }
}

pub fn run(bus: &BusArgs, cmd: SimCommand) -> Result<()> {
    match cmd {
        SimCommand::Pinball(a) => pinball(bus, a),
        SimCommand::Playroom(a) => playroom(bus, a),
        SimCommand::Redroom(a) => redroom(bus, a),
    }
}

fn redroom(bus_args: &BusArgs, a: RedroomArgs) -> Result<()> {
    use skillbus_sim::redroom::{self, Noise, RedRoom, RedRoomOptions};
    let name = Name::new("env", a.name.clone())?;
    let room = redroom::load(&a.task)?;
    if !(a.noise >= 0.0 && a.noise.is_finite() && a.hz > 0.0 && a.hz.is_finite()) {
        anyhow::bail!("--noise must be ≥ 0 and --hz > 0 (finite)");
    }
    let defaults = RedRoomOptions::default();
    let what = format!("the Red Room ({})", room.name);
    let make = |seed| {
        RedRoom::new(
            room.clone(),
            RedRoomOptions {
                seed,
                hz: a.hz,
                noise: Noise::default().scaled(a.noise),
                max_steps: a.max_steps.or(defaults.max_steps),
                ..defaults
            },
        )
    };
    serve(bus_args, &name, a.slots.build(a.seed, make), &what)
}

fn pinball(bus_args: &BusArgs, a: PinballArgs) -> Result<()> {
    let name = Name::new("env", a.name.clone())?;
    let config = PinballConfig::resolve(&a.config)
        .with_context(|| format!("loading Pinball configuration {}", a.config))?;
    let make = |seed| {
        Pinball::new(
            config.clone(),
            PinballOptions {
                rules: a.rules.into(),
                seed,
                max_steps: a.max_steps,
            },
        )
    };
    let envs = a.slots.build(a.seed, make);
    serve(bus_args, &name, envs, &format!("Pinball ({})", a.config))
}

fn playroom(bus_args: &BusArgs, a: PlayroomArgs) -> Result<()> {
    let name = Name::new("env", a.name.clone())?;
    let make = |seed| {
        Playroom::new(PlayroomOptions {
            seed,
            max_steps: a.max_steps,
        })
    };
    let envs = a.slots.build(a.seed, make);
    serve(bus_args, &name, envs, "the Continuous Playroom")
}

impl SlotsArgs {
    /// The slots' environments: slot k made with seed `seed + k`.
    fn build<E>(self, seed: u64, make: impl Fn(u64) -> E) -> Vec<E> {
        (0..u64::from(self.envs))
            .map(|k| make(seed.wrapping_add(k)))
            .collect()
    }
}

/// Serves `envs` as `name` until Ctrl-C/SIGTERM, then closes the bus.
fn serve<E>(bus_args: &BusArgs, name: &Name, envs: Vec<E>, what: &str) -> Result<()>
where
    E: Env + Send + 'static,
{
    let shutdown = crate::signal::shutdown_channel()?;
    let (bus, presence) = bus_args.open_as("sim")?;
    match envs.len() {
        1 => presence.serves(format!("env {name}: {what}")),
        n => presence.serves(format!("env {name}: {n} × {what}")),
    }
    serve_until(&bus, name, envs, what, &shutdown).context("serving the environment")?;
    bus.close()?;
    Ok(())
}
