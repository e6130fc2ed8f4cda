//! `agent flat`: the flat Sarsa learner (seed §3.3.1's baseline) against a remote environment.

use std::time::Instant;

use skillbus_bus::msg::EpisodeStat;
use skillbus_bus::{Bus, Env, Name};
use skillbus_learn::run::EpisodeRecord;
use skillbus_learn::{FlatConfig, FlatLearner};

use super::{AgentError, Done, Remote, rate};

/// The flat agent's settings.
#[derive(Debug, Clone, PartialEq)]
pub struct FlatRun {
    pub remote: Remote,
    pub episodes: u64,
    pub learner: FlatConfig,
    /// Seed of the learner; episode k resets the environment with seed + k.
    pub seed: u64,
    /// Name under which episode statistics are published (`metrics/{agent}/episodes`).
    pub agent: String,
}

/// The header of the lines [`FlatRun::line`] makes.
pub const FLAT_HEADER: &str = "episode  return      steps  steps/s";

impl FlatRun {
    /// The printed line of an episode.
    pub fn line(d: &Done<'_, EpisodeRecord>) -> String {
        let (e, r, rate) = (d.episode, d.report, d.steps_per_second);
        format!("{e:>7}  {:>10.1}  {:>5}  {rate:>8.0}", r.ret, r.steps)
    }

    /// Learns for every episode, publishing each.
    pub fn run(
        &self,
        bus: &Bus,
        mut on_episode: impl FnMut(&Done<'_, EpisodeRecord>),
    ) -> Result<(), AgentError> {
        let mut env = self.remote.connect(bus)?;
        let mut learner = FlatLearner::new(env.spec(), self.learner, self.seed)?;
        let agent = Name::new("agent", self.agent.clone())?;
        let stats = bus.publisher::<EpisodeStat>(bus.keys().episodes(&agent))?;
        for episode in 0..self.episodes {
            let start = Instant::now();
            let rec = learner.episode(&mut env, Some(self.seed.wrapping_add(episode)))?;
            on_episode(&Done {
                episode,
                steps_per_second: rate(rec.steps, start),
                report: &rec,
            });
            stats.put(&rec.to_stat(agent.as_str(), 0, episode))?;
        }
        Ok(())
    }
}
