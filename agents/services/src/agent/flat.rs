//! `agent flat`: the flat Sarsa learner (seed §3.3.1's baseline) against a remote environment.

use std::time::Instant;

use skillbus_bus::msg::EpisodeStat;
use skillbus_bus::{Bus, Env, Name};
use skillbus_learn::run::EpisodeRecord;
use skillbus_learn::{FlatConfig, FlatLearner};

use super::{AgentError, Done, Remote, publish, rate, run_all, run_seed};

/// The flat agent's settings.
#[derive(Debug, Clone, PartialEq)]
pub struct FlatRun {
    pub remote: Remote,
    pub episodes: u64,
    pub learner: FlatConfig,
    /// Seed of the learner; episode k resets the environment with seed + k. With several runs,
    /// run r uses `run_seed(seed, r)` (the harness's run seeds) in its place.
    pub seed: u64,
    /// Name under which episode statistics are published (`metrics/{agent}/episodes`).
    pub agent: String,
    /// Learners at once, run r on slot `remote.slot + r` of a vector environment (1: one
    /// learner on the environment or its slot).
    pub runs: u32,
}

/// The header of the lines [`FlatRun::line`] makes.
pub const FLAT_HEADER: &str = "episode  return      steps  steps/s  run";

impl FlatRun {
    /// The printed line of an episode.
    pub fn line(d: &Done<'_, EpisodeRecord>) -> String {
        let (e, r, rate) = (d.episode, d.report, d.steps_per_second);
        format!(
            "{e:>7}  {:>10.1}  {:>5}  {rate:>8.0}  {:>3}",
            r.ret, r.steps, d.run
        )
    }

    /// Learns for every episode of every run, publishing each.
    pub fn run(
        &self,
        bus: &Bus,
        mut on_episode: impl FnMut(&Done<'_, EpisodeRecord>) + Send,
    ) -> Result<(), AgentError> {
        let agent = Name::new("agent", self.agent.clone())?;
        let stats = bus.publisher::<EpisodeStat>(bus.keys().episodes(&agent))?;
        let one = |run: u32, env: &mut dyn Env, seed: u64, report: &mut dyn FnMut(&Done<'_, _>)| {
            let mut learner = FlatLearner::new(env.spec(), self.learner, seed)?;
            for episode in 0..self.episodes {
                let start = Instant::now();
                let what = format!("run {run} episode {episode}");
                let (rec, interrupted) = self.remote.attempt(&what, || {
                    Ok(learner.episode(env, Some(seed.wrapping_add(episode)))?)
                })?;
                report(&Done {
                    run,
                    episode,
                    steps_per_second: rate(rec.steps, start),
                    report: &rec,
                });
                publish(&stats, &rec, (agent.as_str(), run, episode), interrupted)?;
            }
            Ok(())
        };
        if self.runs <= 1 {
            let mut env = self.remote.connect(bus)?;
            return one(0, &mut env, self.seed, &mut on_episode);
        }
        let envs = self.remote.connect_runs(bus, self.runs)?;
        run_all(envs, on_episode, |run, mut env, report| {
            one(run, &mut env, run_seed(self.seed, u64::from(run)), report)
        })
    }
}
