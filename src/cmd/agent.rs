//! `skillbus agent …`: agents that drive an environment on the bus (`skillbus_services::agent`);
//! this file has their flags and prints a line per episode.

use std::time::Duration;

use anyhow::Result;
use clap::{Args, Subcommand};
use skillbus_learn::FlatConfig;
use skillbus_services::agent::{
    CHAINING_HEADER, ChainingRun, FLAT_HEADER, FlatRun, RANDOM_HEADER, REDROOM_HEADER, RandomRun,
    RedRoomRun, Remote, SkillSource,
};

use super::BusArgs;
use super::chaining_args::ChainingArgs;

#[derive(Debug, Subcommand)]
pub enum AgentCommand {
    /// Uniformly random actions: a baseline, and the demo of the bus end to end.
    Random(RandomArgs),
    /// The flat Sarsa learner (seed §3.3.1's baseline) against a remote environment.
    Flat(FlatArgs),
    /// The skill-chaining agent (seed ch. 3) against a remote environment; announces every
    /// skill whose initiation set has converged on skills/{id}.
    Chaining(Box<ChainingAgentArgs>),
    /// The Continuous Playroom agent (seed §4.2) against a remote Playroom: options per
    /// effector–object target, learned with no abstraction, the given one, abstraction
    /// selection, or given optimal.
    Playroom(Box<super::playroom_agent::PlayroomAgentArgs>),
    /// The Red Room robot (seed ch. 6) against a remote `sim redroom`: learns the task by
    /// sequencing innate controllers (and, with `--skills library`, the library's manipulation
    /// skills for the room's object types); after learning, segments 5 demonstrations of its
    /// solution with the CST service and stores the skills in the library.
    Redroom(RedroomAgentArgs),
}

/// Where the robot's skills come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum SkillsArg {
    /// Innate controllers only.
    None,
    /// The library's manipulation skills for the room's object types.
    Library,
}

#[derive(Debug, Args)]
pub struct RedroomAgentArgs {
    #[command(flatten)]
    pub remote: RemoteArgs,
    #[arg(long, value_enum, default_value = "none")]
    pub skills: SkillsArg,
    /// With `--skills library`: seconds to wait for the library to hold skills for the room.
    #[arg(long, default_value_t = 600.0)]
    pub skill_wait: f64,
    #[arg(long, default_value_t = 10)]
    pub episodes: u64,
    /// Stop at the first solved episode (time to first completion, seed Fig. 6.6).
    #[arg(long)]
    pub until_solved: bool,
    /// Demonstrations of the learned solution segmented into skills (0: acquire none).
    #[arg(long, default_value_t = 5)]
    pub demos: u64,
    /// CST parameters (JSON SegmentParams); default: the seed's for the Red Room (§6.2).
    #[arg(long)]
    pub cst_params: Option<std::path::PathBuf>,
    /// Seeds: run R of `experiment redroom --seed S` is `--seed S --run R`.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    #[arg(long, default_value_t = 0)]
    pub run: u64,
    /// Name for episodes, trajectories and skill ids.
    #[arg(long, default_value = "robot")]
    pub agent: String,
    /// Seconds to wait for the CST service's answer and for each library request.
    #[arg(long, default_value_t = 300.0)]
    pub service_timeout: f64,
}

/// Which environment to drive and how patient to be with it.
#[derive(Debug, Args)]
pub struct RemoteArgs {
    /// Environment to drive.
    #[arg(long, default_value = "pinball")]
    pub env: String,
    /// Seconds to wait for the environment to appear.
    #[arg(long, default_value_t = 10.0)]
    pub wait: f64,
    /// Seconds before a step without reply is an error.
    #[arg(long, default_value_t = 5.0)]
    pub timeout: f64,
    /// The slot to drive when the simulator serves several (`sim … --envs N`).
    #[arg(long)]
    pub slot: Option<u32>,
    /// Seconds an episode may keep failing because the simulator is unreachable (a partition, a
    /// restart) before the agent gives up; meanwhile it retries with backoff and starts the
    /// episode afresh. 0: fail at once.
    #[arg(long, default_value_t = 120.0)]
    pub retry_for: f64,
}

impl RemoteArgs {
    pub fn remote(&self) -> Remote {
        Remote {
            env: self.env.clone(),
            wait: Duration::from_secs_f64(self.wait),
            timeout: Duration::from_secs_f64(self.timeout),
            slot: self.slot,
            retry_for: Duration::from_secs_f64(self.retry_for.max(0.0)),
        }
    }
}

#[derive(Debug, Args)]
pub struct FlatArgs {
    #[command(flatten)]
    pub remote: RemoteArgs,
    #[arg(long, default_value_t = 100)]
    pub episodes: u64,
    #[command(flatten)]
    pub learner: FlatLearnerArgs,
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Name under which episode statistics are published (metrics/{agent}/episodes).
    #[arg(long, default_value = "flat")]
    pub agent: String,
    /// Learners at once, one per slot of a vector environment (`sim … --envs N`) from --slot
    /// (default 0), stepped in shared batches; run r learns with the harness's run seed r of
    /// --seed.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..))]
    pub runs: u32,
}

/// The flat learner's parameters; the defaults are the seed's for the first Pinball instance.
#[derive(Debug, Clone, Args)]
pub struct FlatLearnerArgs {
    /// Step cap per episode.
    #[arg(long, default_value_t = 10_000)]
    pub max_steps: u64,
    /// Order of the full Fourier basis.
    #[arg(long, default_value_t = 4)]
    pub order: u32,
    #[arg(long, default_value_t = 0.001)]
    pub alpha: f64,
    /// Trace decay (the seed names none for Pinball: 0 is its literal reading).
    #[arg(long, default_value_t = 0.0)]
    pub lambda: f64,
    #[arg(long, default_value_t = 0.01)]
    pub epsilon: f64,
    #[arg(long, default_value_t = 1.0)]
    pub gamma: f64,
}

impl FlatLearnerArgs {
    pub fn config(&self) -> FlatConfig {
        FlatConfig {
            order: self.order,
            alpha: self.alpha,
            gamma: self.gamma,
            lambda: self.lambda,
            epsilon: self.epsilon,
            max_steps: self.max_steps,
            ..FlatConfig::pinball()
        }
    }
}

#[derive(Debug, Args)]
pub struct RandomArgs {
    #[command(flatten)]
    pub remote: RemoteArgs,
    #[arg(long, default_value_t = 5)]
    pub episodes: u64,
    /// Step cap per episode (in addition to the environment's own).
    #[arg(long, default_value_t = 1000)]
    pub max_steps: u64,
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
}

#[derive(Debug, Args)]
pub struct ChainingAgentArgs {
    #[command(flatten)]
    pub remote: RemoteArgs,
    #[arg(long, default_value_t = 250)]
    pub episodes: u64,
    #[command(flatten)]
    pub chaining: ChainingArgs,
    /// Seed of the agent; episode k resets the environment with seed + k.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Name under which episode statistics are published (metrics/{agent}/episodes); also
    /// the prefix of the skill ids.
    #[arg(long, default_value = "chaining")]
    pub agent: String,
    /// Announce a new version of every converged skill every N episodes (0: only when it
    /// converges and at the end).
    #[arg(long, default_value_t = 25)]
    pub announce_every: u64,
    /// Learners at once, one per slot of a vector environment (`sim … --envs N`) from --slot
    /// (default 0), stepped in shared batches; run r learns with the harness's run seed r of
    /// --seed.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..))]
    pub runs: u32,
}

pub fn run(bus: &BusArgs, cmd: AgentCommand) -> Result<()> {
    match cmd {
        AgentCommand::Random(a) => random(bus, a),
        AgentCommand::Flat(a) => flat(bus, a),
        AgentCommand::Chaining(a) => chaining(bus, *a),
        AgentCommand::Playroom(a) => super::playroom_agent::playroom(bus, *a),
        AgentCommand::Redroom(a) => redroom(bus, a),
    }
}

fn random(bus_args: &BusArgs, a: RandomArgs) -> Result<()> {
    let (bus, _presence) = bus_args.open_as("agent")?;
    let run = RandomRun {
        remote: a.remote.remote(),
        episodes: a.episodes,
        max_steps: a.max_steps,
        seed: a.seed,
    };
    println!("{RANDOM_HEADER}");
    run.run(&bus, |d| println!("{}", RandomRun::line(d)))?;
    Ok(())
}

fn flat(bus_args: &BusArgs, a: FlatArgs) -> Result<()> {
    let (bus, _presence) = bus_args.open_as("agent")?;
    let run = FlatRun {
        remote: a.remote.remote(),
        episodes: a.episodes,
        learner: a.learner.config(),
        seed: a.seed,
        agent: a.agent,
        runs: a.runs,
    };
    println!("{FLAT_HEADER}");
    run.run(&bus, |d| println!("{}", FlatRun::line(d)))?;
    Ok(())
}

fn chaining(bus_args: &BusArgs, a: ChainingAgentArgs) -> Result<()> {
    let (bus, _presence) = bus_args.open_as("agent")?;
    let run = ChainingRun {
        remote: a.remote.remote(),
        episodes: a.episodes,
        config: a.chaining.config()?,
        seed: a.seed,
        agent: a.agent,
        announce_every: a.announce_every,
        runs: a.runs,
    };
    println!("{CHAINING_HEADER}");
    run.run(&bus, |d| println!("{}", ChainingRun::line(d)))?;
    Ok(())
}

fn redroom(bus_args: &BusArgs, a: RedroomAgentArgs) -> Result<()> {
    let secs = |what: &str, s: f64| {
        Duration::try_from_secs_f64(s).map_err(|_| anyhow::anyhow!("{what} {s} is not a duration"))
    };
    let cst = match &a.cst_params {
        Some(path) => skillbus_experiments::files::read_segment_params(Some(path))?,
        None => skillbus_experiments::studies::redroom::seed_cst_params(),
    };
    let (bus, _presence) = bus_args.open_as("agent")?;
    let run = RedRoomRun {
        remote: a.remote.remote(),
        skills: match a.skills {
            SkillsArg::None => SkillSource::None,
            SkillsArg::Library => SkillSource::Library {
                wait: secs("--skill-wait", a.skill_wait)?,
            },
        },
        episodes: a.episodes,
        until_solved: a.until_solved,
        demos: a.demos,
        seed: a.seed,
        run: a.run,
        agent: a.agent,
        cst,
        service_timeout: secs("--service-timeout", a.service_timeout)?,
    };
    println!("{REDROOM_HEADER}");
    let report = run.run(&bus, |d| println!("{}", RedRoomRun::line(d)))?;
    if !report.skills_used.is_empty() {
        println!("skills from the library: {}", report.skills_used.join(", "));
    }
    match report.first_completion {
        Some(m) => println!("first completion after {m:.2} simulated minutes"),
        None => println!("not solved in {} episodes", report.minutes.len()),
    }
    for (id, version, tags) in &report.stored {
        println!("stored {id} v{version} [{}]", tags.join(", "));
    }
    Ok(())
}
