//! `skillbus agent …`: agents that drive an environment on the bus.

use std::time::{Duration, Instant};

use anyhow::{Context, Result, bail};
use clap::{Args, Subcommand};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use skillbus_bus::env::RemoteEnv;
use skillbus_bus::msg::{Action, ActionSpace, EpisodeStat};
use skillbus_bus::{Env, Name};
use skillbus_chaining::{Announcer, ChainingAgent};
use skillbus_learn::{FlatConfig, FlatLearner};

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
}

impl RemoteArgs {
    pub fn connect(&self, bus: &skillbus_bus::Bus) -> Result<RemoteEnv> {
        let name = Name::new("env", self.env.clone())?;
        RemoteEnv::connect(
            bus,
            &name,
            Duration::from_secs_f64(self.wait),
            Duration::from_secs_f64(self.timeout),
        )
        .with_context(|| format!("connecting to environment {name}"))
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
}

pub fn run(bus: &BusArgs, cmd: AgentCommand) -> Result<()> {
    match cmd {
        AgentCommand::Random(a) => random(bus, a),
        AgentCommand::Flat(a) => flat(bus, a),
        AgentCommand::Chaining(a) => chaining(bus, *a),
        AgentCommand::Playroom(a) => super::playroom_agent::playroom(bus, *a),
    }
}

fn random(bus_args: &BusArgs, a: RandomArgs) -> Result<()> {
    let (bus, _presence) = bus_args.open_as("agent")?;
    let mut env = a.remote.connect(&bus)?;
    let ActionSpace::Discrete { names } = &env.spec().actions else {
        bail!("the random agent needs a discrete action space");
    };
    let n_actions = names.len() as u32;
    let agent = Name::new("agent", "random")?;
    let stats = bus.publisher::<EpisodeStat>(bus.keys().episodes(&agent))?;
    let mut rng = ChaCha8Rng::seed_from_u64(a.seed);
    println!("episode  return      steps  end        steps/s");
    for episode in 0..a.episodes {
        env.reset(Some(a.seed.wrapping_add(episode)))?;
        let (mut ret, mut steps, mut end) = (0.0, 0u64, "cap");
        let start = Instant::now();
        while steps < a.max_steps {
            let tr = env.step(&Action::Discrete(rng.random_range(0..n_actions)))?;
            ret += tr.reward;
            steps += 1;
            if tr.terminal {
                end = "goal";
                break;
            }
            if tr.truncated {
                end = "truncated";
                break;
            }
        }
        let rate = steps as f64 / start.elapsed().as_secs_f64().max(1e-9);
        println!("{episode:>7}  {ret:>10.1}  {steps:>5}  {end:<9}  {rate:>8.0}");
        stats.put(&EpisodeStat {
            agent: agent.to_string(),
            run: 0,
            episode,
            ret,
            steps,
            options_used: vec![],
        })?;
    }
    Ok(())
}

fn flat(bus_args: &BusArgs, a: FlatArgs) -> Result<()> {
    let (bus, _presence) = bus_args.open_as("agent")?;
    let mut env = a.remote.connect(&bus)?;
    let mut learner = FlatLearner::new(env.spec(), a.learner.config(), a.seed)?;
    let agent = Name::new("agent", a.agent.clone())?;
    let stats = bus.publisher::<EpisodeStat>(bus.keys().episodes(&agent))?;
    println!("episode  return      steps  steps/s");
    for episode in 0..a.episodes {
        let start = Instant::now();
        let rec = learner.episode(&mut env, Some(a.seed.wrapping_add(episode)))?;
        let rate = rec.steps as f64 / start.elapsed().as_secs_f64().max(1e-9);
        println!(
            "{episode:>7}  {:>10.1}  {:>5}  {rate:>8.0}",
            rec.ret, rec.steps
        );
        stats.put(&rec.to_stat(agent.as_str(), 0, episode))?;
    }
    Ok(())
}

fn chaining(bus_args: &BusArgs, a: ChainingAgentArgs) -> Result<()> {
    let (bus, _presence) = bus_args.open_as("agent")?;
    let mut env = a.remote.connect(&bus)?;
    let mut agent = ChainingAgent::new(env.spec(), a.chaining.config()?, a.seed)?;
    let name = Name::new("agent", a.agent.clone())?;
    agent.set_skill_prefix(format!("{name}-"));
    let stats = bus.publisher::<EpisodeStat>(bus.keys().episodes(&name))?;
    let note = format!("skill chaining, seed {}", a.seed);
    let who = Announcer {
        env: &a.remote.env,
        agent: name.as_str(),
        note: &note,
    };
    println!("episode  return      steps  options  steps/s");
    for episode in 0..a.episodes {
        let start = Instant::now();
        let report = agent.episode(&mut env, Some(a.seed.wrapping_add(episode)), false)?;
        let rec = &report.record;
        let rate = rec.steps as f64 / start.elapsed().as_secs_f64().max(1e-9);
        let used: u32 = rec.options_used.iter().map(|(_, n)| n).sum();
        println!(
            "{episode:>7}  {:>10.1}  {:>5}  {used:>7}  {rate:>8.0}",
            rec.ret, rec.steps
        );
        stats.put(&rec.to_stat(name.as_str(), 0, episode))?;
        let last = episode + 1 == a.episodes;
        let every = a.announce_every > 0 && (episode + 1) % a.announce_every == 0;
        let due: Vec<usize> = if last || every {
            (0..agent.tree().nodes.len()).collect()
        } else {
            report.changes.converged.clone()
        };
        for node in due {
            let version = agent.tree().nodes[node].announced + 1;
            let Some(def) = agent.skill_def(node, version, &who, skillbus_bus::presence::now_ms())
            else {
                continue;
            };
            let id = Name::new("skill", def.id.clone())?;
            bus.put(&bus.keys().skill(&id), &def)
                .with_context(|| format!("announcing skill {id}"))?;
            agent.mark_announced(node);
            tracing::info!(skill = %id, version, "announced");
        }
    }
    Ok(())
}
