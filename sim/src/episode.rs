//! Episode bookkeeping every simulator shares: the episode counter, the step index within the
//! episode, the step cap, and whether a step is allowed now (not before the first reset, not
//! after the episode ended).

use skillbus_wire::EnvError;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Phase {
    NotReset,
    Running,
    Over,
}

/// Where an environment is between calls.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EpisodeClock {
    phase: Phase,
    /// The last reset's episode number (`None` before the first reset).
    episode: Option<u64>,
    /// Steps taken in the current episode.
    t: u64,
    /// The step that reaches it is `truncated` (0 behaves like 1).
    max_steps: Option<u64>,
}

impl EpisodeClock {
    pub fn new(max_steps: Option<u64>) -> EpisodeClock {
        EpisodeClock {
            phase: Phase::NotReset,
            episode: None,
            t: 0,
            max_steps,
        }
    }

    /// Starts the next episode; returns its number (0 first).
    pub fn begin(&mut self) -> u64 {
        let episode = self.episode.map_or(0, |e| e + 1);
        self.episode = Some(episode);
        self.t = 0;
        self.phase = Phase::Running;
        episode
    }

    /// Steps taken in the current episode.
    pub fn t(&self) -> u64 {
        self.t
    }

    /// The current episode, if a step may be taken now.
    ///
    /// # Errors
    /// [`EnvError::NotReset`] before the first reset, [`EnvError::EpisodeOver`] after the
    /// episode ended.
    pub fn running(&self) -> Result<u64, EnvError> {
        match (self.phase, self.episode) {
            (Phase::Running, Some(e)) => Ok(e),
            (Phase::Over, Some(e)) => Err(EnvError::EpisodeOver {
                episode: e,
                t: self.t,
            }),
            _ => Err(EnvError::NotReset),
        }
    }

    /// Records a step that did (`terminal`) or did not end the episode; returns the step's
    /// index and whether the step cap cut the episode there.
    pub fn step(&mut self, terminal: bool) -> (u64, bool) {
        let t = self.t;
        self.t += 1;
        let truncated = !terminal && self.max_steps.is_some_and(|m| self.t >= m);
        if terminal || truncated {
            self.phase = Phase::Over;
        }
        (t, truncated)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn phases_and_cap() {
        let mut c = EpisodeClock::new(Some(2));
        assert!(matches!(c.running(), Err(EnvError::NotReset)));
        assert_eq!(c.begin(), 0);
        assert_eq!(c.running().unwrap(), 0);
        assert_eq!(c.step(false), (0, false));
        assert_eq!(c.step(false), (1, true));
        assert!(matches!(
            c.running(),
            Err(EnvError::EpisodeOver { episode: 0, t: 2 })
        ));
        assert_eq!(c.begin(), 1);
        assert_eq!(c.step(true), (0, false));
        assert!(c.running().is_err());
        let mut free = EpisodeClock::new(None);
        free.begin();
        assert_eq!(free.step(false), (0, false));
        assert_eq!(free.t(), 1);
    }
}
