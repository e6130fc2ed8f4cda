//! `RemoteEnv`: an [`Env`] whose simulator runs in another process, reached over the bus by its
//! own queries or as one slot of a [`super::VecEnv`].

use std::time::Duration;

use super::vector::SlotLink;
use super::{Env, EnvError};
use crate::BusError;
use crate::endpoints::Querier;
use crate::keys::Name;
use crate::msg::{Action, EnvSpec, Observation, Reset, StepRequest, Transition};
use crate::session::Bus;

/// A simulator in another process, driven through `sim/{env}/{spec,reset,step}`, or one slot of
/// a vector environment driven through `sim/{env}/batch` ([`super::VecEnv::into_slots`]).
///
/// Every call has a timeout: a simulator that has gone away is a [`BusError::Timeout`] or
/// [`BusError::NoResponder`] within it, never a hang.
#[derive(Debug)]
pub struct RemoteEnv {
    name: Name,
    spec: EnvSpec,
    link: Link,
    /// `(episode, next t)` of the current episode; `None` before the first reset or after the end.
    cursor: Option<(u64, u64)>,
    ended: Option<(u64, u64)>,
}

/// How calls reach the simulator.
#[derive(Debug)]
enum Link {
    Single(Box<Single>),
    Slot(SlotLink),
}

/// The simulator's own reset and step queryables.
#[derive(Debug)]
struct Single {
    reset: Querier<Reset, Observation>,
    step: Querier<StepRequest, Transition>,
}

impl RemoteEnv {
    /// Connects to environment `name`, waiting up to `wait` for it to appear; each later call
    /// times out after `timeout`. A simulator serving several slots is refused
    /// ([`BusError::Slots`]): take one with [`super::VecEnv::into_slots`].
    pub fn connect(
        bus: &Bus,
        name: &Name,
        wait: Duration,
        timeout: Duration,
    ) -> Result<RemoteEnv, BusError> {
        let keys = bus.keys();
        let spec_key = keys.sim_spec(name);
        let spec = bus.get_waiting::<EnvSpec>(&spec_key, wait, timeout)?;
        if spec.envs != 1 {
            return Err(BusError::Slots {
                key: spec_key,
                envs: spec.envs,
            });
        }
        let link = Link::Single(Box::new(Single {
            reset: bus.querier(keys.sim_reset(name), timeout)?,
            step: bus.querier(keys.sim_step(name), timeout)?,
        }));
        Ok(RemoteEnv::over(name.clone(), spec, link))
    }

    /// Slot `link` of a vector environment.
    pub(super) fn slot(name: Name, mut spec: EnvSpec, link: SlotLink) -> RemoteEnv {
        spec.envs = 1;
        RemoteEnv::over(name, spec, Link::Slot(link))
    }

    fn over(name: Name, spec: EnvSpec, link: Link) -> RemoteEnv {
        RemoteEnv {
            name,
            spec,
            link,
            cursor: None,
            ended: None,
        }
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
        let obs = match &self.link {
            Link::Single(single) => single.reset.call(&Reset { seed })?,
            Link::Slot(link) => link.reset(seed)?,
        };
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
        let request = StepRequest {
            episode,
            t,
            action: action.clone(),
        };
        let tr = match &self.link {
            Link::Single(single) => single.step.call(&request)?,
            Link::Slot(link) => link.step(request)?,
        };
        if tr.done() {
            self.cursor = None;
            self.ended = Some((episode, t + 1));
        } else {
            self.cursor = Some((episode, t + 1));
        }
        Ok(tr)
    }
}
