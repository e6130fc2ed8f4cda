//! One episode of the Playroom agent on any [`Env`]: the in-process simulator or a
//! `RemoteEnv` on another host, with the same code.

use skillbus_learn::run::EpisodeRecord;
use skillbus_wire::Env;
use skillbus_wire::msg::Action;

use crate::agent::{EpisodeChanges, PlayroomAgent};
use crate::error::PlayroomError;

/// What one episode did.
#[derive(Debug, Clone, PartialEq)]
pub struct EpisodeReport {
    /// Return, primitive steps, and executions per option (target name).
    pub record: EpisodeRecord,
    /// Whether the monkey squeaked (the task was solved) rather than the step cap cutting it.
    pub solved: bool,
    pub changes: EpisodeChanges,
}

impl PlayroomAgent {
    /// Runs one episode on `env` (reset with `reset_seed`), learning, for at most
    /// `config().max_steps` steps.
    ///
    /// # Errors
    /// The environment failed, or a learning update or a selection session did.
    pub fn episode<E: Env + ?Sized>(
        &mut self,
        env: &mut E,
        reset_seed: Option<u64>,
    ) -> Result<EpisodeReport, PlayroomError> {
        let obs = env.reset(reset_seed)?;
        let mut action = self.begin(&obs.state)?;
        let (mut ret, mut steps) = (0.0, 0u64);
        let mut solved;
        let cap = self.config().max_steps;
        loop {
            let tr = env.step(&Action::Discrete(action))?;
            ret += tr.reward;
            steps += 1;
            solved = tr.terminal;
            let last = !tr.terminal && (tr.truncated || steps >= cap);
            match self.observe(tr.reward, &tr.next_state, tr.terminal, last)? {
                Some(a) => action = a,
                None => break,
            }
        }
        let changes = self.end_episode();
        Ok(EpisodeReport {
            record: EpisodeRecord::new(ret, steps).with_options(changes.used.clone()),
            solved,
            changes,
        })
    }
}
