//! `agent random`: uniformly random actions, a baseline and the demo of the bus end to end.

use std::time::Instant;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use skillbus_bus::msg::{Action, ActionSpace, EpisodeStat};
use skillbus_bus::{Bus, Env, Name};

use super::{AgentError, Done, Remote, rate};

/// The random agent's settings.
#[derive(Debug, Clone, PartialEq)]
pub struct RandomRun {
    pub remote: Remote,
    pub episodes: u64,
    /// Step cap per episode (in addition to the environment's own).
    pub max_steps: u64,
    /// Seed of the actions; episode k resets the environment with seed + k.
    pub seed: u64,
}

/// A random episode: its return, length and how it ended.
#[derive(Debug, Clone, PartialEq)]
pub struct RandomEpisode {
    pub ret: f64,
    pub steps: u64,
    /// `goal`, `truncated` (by the environment) or `cap` (by `max_steps`).
    pub end: &'static str,
}

/// The header of the lines [`RandomRun::line`] makes.
pub const RANDOM_HEADER: &str = "episode  return      steps  end        steps/s";

impl RandomRun {
    /// The printed line of an episode.
    pub fn line(d: &Done<'_, RandomEpisode>) -> String {
        let (e, r, rate) = (d.episode, d.report, d.steps_per_second);
        format!(
            "{e:>7}  {:>10.1}  {:>5}  {:<9}  {rate:>8.0}",
            r.ret, r.steps, r.end
        )
    }

    /// Runs every episode, publishing each on `metrics/random/episodes`.
    pub fn run(
        &self,
        bus: &Bus,
        mut on_episode: impl FnMut(&Done<'_, RandomEpisode>),
    ) -> Result<(), AgentError> {
        let mut env = self.remote.connect(bus)?;
        let ActionSpace::Discrete { names } = &env.spec().actions else {
            return Err(AgentError::NotDiscrete);
        };
        let n_actions = names.len() as u32;
        let agent = Name::new("agent", "random")?;
        let stats = bus.publisher::<EpisodeStat>(bus.keys().episodes(&agent))?;
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        for episode in 0..self.episodes {
            env.reset(Some(self.seed.wrapping_add(episode)))?;
            let (mut ret, mut steps, mut end) = (0.0, 0u64, "cap");
            let start = Instant::now();
            while steps < self.max_steps {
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
            let report = RandomEpisode { ret, steps, end };
            on_episode(&Done {
                run: 0,
                episode,
                steps_per_second: rate(steps, start),
                report: &report,
            });
            stats.put(&EpisodeStat {
                interrupted: 0,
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
}
