//! `agent chaining`: the skill-chaining agent (seed ch. 3) against a remote environment,
//! announcing every skill whose initiation set has converged on `skills/{id}`.

use std::time::Instant;

use skillbus_bus::msg::EpisodeStat;
use skillbus_bus::{Bus, Env, Name};
use skillbus_chaining::{Announcer, ChainingAgent, ChainingConfig, EpisodeReport};

use super::{AgentError, Done, Remote, publish, rate, run_all, run_seed};

/// The chaining agent's settings.
#[derive(Debug, Clone, PartialEq)]
pub struct ChainingRun {
    pub remote: Remote,
    pub episodes: u64,
    pub config: ChainingConfig,
    /// Seed of the agent; episode k resets the environment with seed + k. With several runs,
    /// run r uses `run_seed(seed, r)` (the harness's run seeds) in its place.
    pub seed: u64,
    /// Name under which episode statistics are published (`metrics/{agent}/episodes`); also
    /// the prefix of the skill ids.
    pub agent: String,
    /// Announce a new version of every converged skill every N episodes (0: only when it
    /// converges and at the end).
    pub announce_every: u64,
    /// Agents at once, run r on slot `remote.slot + r` of a vector environment, its skills named
    /// `{agent}-r{r}-…` (1: one agent on the environment or its slot, skills `{agent}-…`).
    pub runs: u32,
}

/// The header of the lines [`ChainingRun::line`] makes.
pub const CHAINING_HEADER: &str = "episode  return      steps  options  steps/s  run";

impl ChainingRun {
    /// The printed line of an episode (options: executions started).
    pub fn line(d: &Done<'_, EpisodeReport>) -> String {
        let (e, r, rate) = (d.episode, &d.report.record, d.steps_per_second);
        let used: u32 = r.options_used.iter().map(|(_, n)| n).sum();
        format!(
            "{e:>7}  {:>10.1}  {:>5}  {used:>7}  {rate:>8.0}  {:>3}",
            r.ret, r.steps, d.run
        )
    }

    /// Learns for every episode of every run, publishing each and announcing the skills due.
    pub fn run(
        &self,
        bus: &Bus,
        mut on_episode: impl FnMut(&Done<'_, EpisodeReport>) + Send,
    ) -> Result<(), AgentError> {
        if self.runs <= 1 {
            let mut env = self.remote.connect(bus)?;
            return self.run_one(bus, 0, &mut env, self.seed, &mut on_episode);
        }
        let envs = self.remote.connect_runs(bus, self.runs)?;
        run_all(envs, on_episode, |run, mut env, report| {
            let seed = run_seed(self.seed, u64::from(run));
            self.run_one(bus, run, &mut env, seed, report)
        })
    }

    fn run_one(
        &self,
        bus: &Bus,
        run: u32,
        env: &mut dyn Env,
        seed: u64,
        on_episode: &mut dyn FnMut(&Done<'_, EpisodeReport>),
    ) -> Result<(), AgentError> {
        let mut agent = ChainingAgent::new(env.spec(), self.config, seed)?;
        let name = Name::new("agent", self.agent.clone())?;
        agent.set_skill_prefix(if self.runs <= 1 {
            format!("{name}-")
        } else {
            format!("{name}-r{run}-")
        });
        let stats = bus.publisher::<EpisodeStat>(bus.keys().episodes(&name))?;
        let note = format!("skill chaining, seed {seed}");
        let who = Announcer {
            env: &self.remote.env,
            agent: name.as_str(),
            note: &note,
        };
        for episode in 0..self.episodes {
            let start = Instant::now();
            let what = format!("run {run} episode {episode}");
            let (report, interrupted) = self.remote.attempt(&what, || {
                Ok(agent.episode(env, Some(seed.wrapping_add(episode)), false)?)
            })?;
            let rec = &report.record;
            on_episode(&Done {
                run,
                episode,
                steps_per_second: rate(rec.steps, start),
                report: &report,
            });
            publish(&stats, rec, (name.as_str(), run, episode), interrupted)?;
            let last = episode + 1 == self.episodes;
            let every = self.announce_every > 0 && (episode + 1) % self.announce_every == 0;
            let due: Vec<usize> = if last || every {
                (0..agent.tree().nodes.len()).collect()
            } else {
                report.changes.converged.clone()
            };
            for node in due {
                let version = agent.tree().nodes[node].announced + 1;
                let now = skillbus_bus::presence::now_ms();
                let Some(def) = agent.skill_def(node, version, &who, now) else {
                    continue;
                };
                let id = Name::new("skill", def.id.clone())?;
                bus.put(&bus.keys().skill(&id), &def)
                    .map_err(|source| AgentError::Announce {
                        id: id.clone(),
                        source,
                    })?;
                agent.mark_announced(node);
                tracing::info!(skill = %id, version, "announced");
            }
        }
        Ok(())
    }
}
