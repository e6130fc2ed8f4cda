//! `RemoteEnv`: an [`Env`] whose simulator runs in another process, reached over the bus.

use std::time::Duration;

use super::{Env, EnvError};
use crate::BusError;
use crate::endpoints::Querier;
use crate::keys::Name;
use crate::msg::{Action, EnvSpec, Observation, Reset, StepRequest, Transition};
use crate::session::Bus;

/// A simulator in another process, driven through `sim/{env}/{spec,reset,step}`.
///
/// Every call has a timeout: a simulator that has gone away is a [`BusError::Timeout`] or
/// [`BusError::NoResponder`] within it, never a hang.
#[derive(Debug)]
pub struct RemoteEnv {
    name: Name,
    spec: EnvSpec,
    reset: Querier<Reset, Observation>,
    step: Querier<StepRequest, Transition>,
    /// `(episode, next t)` of the current episode; `None` before the first reset or after the end.
    cursor: Option<(u64, u64)>,
    ended: Option<(u64, u64)>,
}

impl RemoteEnv {
    /// Connects to environment `name`, waiting up to `wait` for it to appear; each later call
    /// times out after `timeout`.
    pub fn connect(
        bus: &Bus,
        name: &Name,
        wait: Duration,
        timeout: Duration,
    ) -> Result<RemoteEnv, BusError> {
        let keys = bus.keys();
        let spec_key = keys.sim_spec(name);
        let spec = bus.get_waiting::<EnvSpec>(&spec_key, wait, timeout)?;
        Ok(RemoteEnv {
            name: name.clone(),
            spec,
            reset: bus.querier(keys.sim_reset(name), timeout)?,
            step: bus.querier(keys.sim_step(name), timeout)?,
            cursor: None,
            ended: None,
        })
    }

    /// The environment's name on the bus.
    pub fn name(&self) -> &Name {
        &self.name
    }
}

impl Env for RemoteEnv {
    fn spec(&self) -> &EnvSpec {
        &self.spec
    }

    fn reset(&mut self, seed: Option<u64>) -> Result<Observation, EnvError> {
        self.cursor = None;
        let obs = self.reset.call(&Reset { seed })?;
        self.cursor = Some((obs.episode, 0));
        self.ended = None;
        Ok(obs)
    }

    fn step(&mut self, action: &Action) -> Result<Transition, EnvError> {
        let Some((episode, t)) = self.cursor else {
            return Err(match self.ended {
                Some((episode, t)) => EnvError::EpisodeOver { episode, t },
                None => EnvError::NotReset,
            });
        };
        self.spec
            .actions
            .check(action)
            .map_err(EnvError::InvalidAction)?;
        let tr = self.step.call(&StepRequest {
            episode,
            t,
            action: action.clone(),
        })?;
        if tr.done() {
            self.cursor = None;
            self.ended = Some((episode, t + 1));
        } else {
            self.cursor = Some((episode, t + 1));
        }
        Ok(tr)
    }
}
