//! `agent playroom`: the Continuous Playroom agent (seed §4.2.1–4.2.2) against a remote
//! Playroom, its selection options' sessions in process or in the selection service.

use std::time::{Duration, Instant};

use skillbus_abstraction::{SelectionSession, SelectorConfig};
use skillbus_bus::msg::{EpisodeStat, LibrarySource, SelectionParams, SelectionSetup};
use skillbus_bus::{Bus, Env, Name};
use skillbus_playroom::{
    EpisodeReport, OptionKind, PlayroomAgent, PlayroomConfig, SessionFactory, local_sessions,
};

use super::{AgentError, Done, Remote, rate};
use crate::abstraction::RemoteSession;

/// Where selection options run their abstraction selection.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SelectionWhere {
    /// In this process.
    Local,
    /// In the abstraction-selection service on the bus, one session per option; the library
    /// is the one in the environment's spec.
    Remote,
}

/// The Playroom agent's settings.
#[derive(Debug, Clone, PartialEq)]
pub struct PlayroomRun {
    pub remote: Remote,
    /// How options learn their policies.
    pub kind: OptionKind,
    pub config: PlayroomConfig,
    /// Where abstraction selection runs (for [`OptionKind::Selection`]).
    pub selection: SelectionWhere,
    /// How long a remote selection request may take (at least the remote's timeout).
    pub select_timeout: Duration,
    pub episodes: u64,
    /// Seed of the agent; episode k resets the environment with seed + k.
    pub seed: u64,
    /// Name under which episode statistics are published (`metrics/{agent}/episodes`).
    pub agent: String,
}

/// The header of the lines [`PlayroomRun::lines`] makes.
pub const PLAYROOM_HEADER: &str = "episode  return        steps  solved  options  steps/s";

impl PlayroomRun {
    /// The printed lines of an episode: its line, then one per option created and per
    /// commitment or switch of a selection.
    pub fn lines(d: &Done<'_, EpisodeReport>) -> Vec<String> {
        let (e, report, rate) = (d.episode, d.report, d.steps_per_second);
        let rec = &report.record;
        let used: u32 = rec.options_used.iter().map(|(_, n)| n).sum();
        let mut lines = vec![format!(
            "{e:>7}  {:>12.1}  {:>7}  {:>6}  {used:>7}  {rate:>8.0}",
            rec.ret, rec.steps, report.solved
        )];
        for o in &report.changes.created {
            lines.push(format!("         created option {o}"));
        }
        for s in &report.changes.switches {
            lines.push(format!(
                "         option {}: {} → {} (confidence {:.3}, {} trajectories)",
                s.option, s.from, s.to, s.confidence, s.trajectories
            ));
        }
        lines
    }

    /// Learns for every episode, publishing each.
    pub fn run(
        &self,
        bus: &Bus,
        mut on_episode: impl FnMut(&Done<'_, EpisodeReport>),
    ) -> Result<(), AgentError> {
        let mut env = self.remote.connect(bus)?;
        let cfg = self.config;
        let sessions: Option<SessionFactory> = match (self.kind, self.selection) {
            (OptionKind::Selection, SelectionWhere::Local) => Some(local_sessions(
                env.spec().abstractions.clone(),
                cfg.selection.selector,
            )),
            (OptionKind::Selection, SelectionWhere::Remote) => Some(remote_sessions(
                bus,
                &self.remote.env,
                cfg.selection.selector,
                self.remote.timeout.max(self.select_timeout),
            )),
            _ => None,
        };
        let mut agent = PlayroomAgent::new(env.spec(), self.kind, cfg, self.seed, sessions)?;
        let name = Name::new("agent", self.agent.clone())?;
        let stats = bus.publisher::<EpisodeStat>(bus.keys().episodes(&name))?;
        for episode in 0..self.episodes {
            let start = Instant::now();
            let report = agent.episode(&mut env, Some(self.seed.wrapping_add(episode)))?;
            on_episode(&Done {
                run: 0,
                episode,
                steps_per_second: rate(report.record.steps, start),
                report: &report,
            });
            stats.put(&report.record.to_stat(name.as_str(), 0, episode))?;
        }
        Ok(())
    }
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
