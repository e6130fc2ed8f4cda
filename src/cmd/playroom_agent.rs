//! `skillbus agent playroom`: the Continuous Playroom agent (seed §4.2.1–4.2.2) against a
//! remote Playroom; publishes every episode on `metrics/{agent}/episodes`.

use std::time::{Duration, Instant};

use anyhow::Result;
use clap::{Args, ValueEnum};
use skillbus_abstraction::{SelectionSession, SelectorConfig};
use skillbus_bus::msg::{EpisodeStat, LibrarySource, SelectionParams, SelectionSetup};
use skillbus_bus::{Bus, Env, Name};
use skillbus_playroom::{OptionKind, PlayroomAgent, SessionFactory, local_sessions};
use skillbus_services::abstraction::RemoteSession;

use super::BusArgs;
use super::agent::RemoteArgs;
use super::playroom_args::{OptionsArg, PlayroomArgs};

/// Where selection options run their abstraction selection.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SelectionWhere {
    /// In this process.
    Local,
    /// In the abstraction-selection service on the bus (`skillbus serve abstraction`), one
    /// session per option; the library is the one in the environment's spec.
    Remote,
}

#[derive(Debug, Args)]
pub struct PlayroomAgentArgs {
    #[command(flatten)]
    pub remote: RemoteArgs,
    /// How options learn their policies.
    #[arg(long, value_enum, default_value = "select")]
    pub options: OptionsArg,
    /// Where abstraction selection runs (for `--options select`).
    #[arg(long, value_enum, default_value = "local")]
    pub selection: SelectionWhere,
    #[arg(long, default_value_t = 30)]
    pub episodes: u64,
    #[command(flatten)]
    pub playroom: PlayroomArgs,
    /// Seconds a remote selection request may take (`--selection remote`).
    #[arg(long, default_value_t = 30.0)]
    pub select_timeout: f64,
    /// Seed of the agent; episode k resets the environment with seed + k.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Name under which episode statistics are published (metrics/{agent}/episodes).
    #[arg(long, default_value = "playroom")]
    pub agent: String,
}

pub fn playroom(bus_args: &BusArgs, a: PlayroomAgentArgs) -> Result<()> {
    let (bus, _presence) = bus_args.open_as("agent")?;
    let mut env = a.remote.connect(&bus)?;
    let cfg = a.playroom.config();
    let kind = OptionKind::from(a.options);
    let sessions: Option<SessionFactory> = match (kind, a.selection) {
        (OptionKind::Selection, SelectionWhere::Local) => Some(local_sessions(
            env.spec().abstractions.clone(),
            cfg.selection.selector,
        )),
        (OptionKind::Selection, SelectionWhere::Remote) => Some(remote_sessions(
            &bus,
            &a.remote.env,
            cfg.selection.selector,
            Duration::from_secs_f64(a.remote.timeout.max(a.select_timeout)),
        )),
        _ => None,
    };
    let mut agent = PlayroomAgent::new(env.spec(), kind, cfg, a.seed, sessions)?;
    let name = Name::new("agent", a.agent.clone())?;
    let stats = bus.publisher::<EpisodeStat>(bus.keys().episodes(&name))?;
    println!("episode  return        steps  solved  options  steps/s");
    for episode in 0..a.episodes {
        let start = Instant::now();
        let report = agent.episode(&mut env, Some(a.seed.wrapping_add(episode)))?;
        let rec = &report.record;
        let rate = rec.steps as f64 / start.elapsed().as_secs_f64().max(1e-9);
        let used: u32 = rec.options_used.iter().map(|(_, n)| n).sum();
        println!(
            "{episode:>7}  {:>12.1}  {:>7}  {:>6}  {used:>7}  {rate:>8.0}",
            rec.ret, rec.steps, report.solved
        );
        for o in &report.changes.created {
            println!("         created option {o}");
        }
        for s in &report.changes.switches {
            println!(
                "         option {}: {} → {} (confidence {:.3}, {} trajectories)",
                s.option, s.from, s.to, s.confidence, s.trajectories
            );
        }
        stats.put(&rec.to_stat(name.as_str(), 0, episode))?;
    }
    Ok(())
}

/// Sessions in the selection service: each option opens its own (named by the bus and a
/// counter), over the library of env `env`'s spec, with the parameters of `config`.
fn remote_sessions(
    bus: &Bus,
    env: &str,
    config: SelectorConfig,
    timeout: Duration,
) -> SessionFactory {
    let bus = bus.clone();
    let env = env.to_owned();
    Box::new(move |target| {
        let setup = SelectionSetup {
            library: LibrarySource::Env(env.clone()),
            state_dim: None,
            num_actions: None,
            params: SelectionParams {
                rho: config.rho,
                eta: config.eta,
                gamma: config.gamma,
                selection_order: config.selection_order,
                prior: Vec::new(),
                seed: config.seed,
                sample_count: config.sample_count,
            },
        };
        let session = RemoteSession::new(&bus, setup, timeout);
        tracing::info!(
            "option {}: selection session {}",
            target.name(),
            session.id()
        );
        Ok(Box::new(session) as Box<dyn SelectionSession>)
    })
}
