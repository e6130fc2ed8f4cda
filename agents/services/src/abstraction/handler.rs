//! Answering one `abstraction/select` request: resolve the library (inline, or the env's spec
//! fetched from `sim/{env}/spec`), build or find the session's selector, add the trajectories
//! (all of a request or none), select, reply. Every refusal is a message saying what is wrong.

use std::borrow::Cow;
use std::time::{Duration, Instant};

use skillbus_bus::msg::{
    Abstraction, EnvSpec, LibrarySource, SelectionReply, SelectionRequest, SelectionSetup,
    Trajectory,
};
use skillbus_bus::{Bus, Name};

use super::sessions::Sessions;
use skillbus_abstraction::wire::{reply_of, selector_of, shape_of};
use skillbus_abstraction::{SelectError, Selector};

/// Longest session id accepted.
pub const MAX_SESSION_ID: usize = 200;

/// Why a request was refused: the message sent back.
pub type Refusal = String;

/// The service's request handler: its name, its sessions, and the bus to fetch specs on.
#[derive(Debug)]
pub struct Handler {
    pub name: String,
    pub sessions: Sessions,
    bus: Bus,
    spec_timeout: Duration,
}

fn text(e: SelectError) -> Refusal {
    e.to_string()
}

/// Adds every trajectory in order; stops at the first bad one.
fn observe_all(sel: &mut Selector, trajectories: &[Trajectory]) -> Result<(), Refusal> {
    for t in trajectories {
        sel.observe_trajectory(t).map_err(text)?;
    }
    Ok(())
}

impl Handler {
    pub fn new(name: String, sessions: Sessions, bus: Bus, spec_timeout: Duration) -> Handler {
        Handler {
            name,
            sessions,
            bus,
            spec_timeout,
        }
    }

    /// Answers `req` at time `now` (idle sessions are dropped first).
    pub fn handle(
        &mut self,
        req: SelectionRequest,
        now: Instant,
    ) -> Result<SelectionReply, Refusal> {
        self.sessions.expire(now);
        let SelectionRequest {
            session,
            setup,
            trajectories,
            finish,
        } = req;
        let Some(id) = session else {
            if finish {
                return Err("finish needs a session id".to_owned());
            }
            let setup = setup.ok_or(
                "a request without a session id needs a setup (the library and the parameters)",
            )?;
            return self.once(&setup, &trajectories);
        };
        if id.is_empty() || id.len() > MAX_SESSION_ID {
            return Err(format!(
                "a session id must have 1 to {MAX_SESSION_ID} bytes, this one has {}",
                id.len()
            ));
        }
        if self.sessions.get_mut(&id, now).is_some() {
            return self.resume(id, setup.as_ref(), &trajectories, finish, now);
        }
        let Some(setup) = setup else {
            return Err(format!(
                "unknown session {id:?}: never opened here, finished, or idle for longer than {}s; open a new one with a setup",
                self.sessions.idle_timeout().as_secs_f64()
            ));
        };
        self.open(id, setup, &trajectories, finish, now)
    }

    /// A request without a session.
    fn once(
        &self,
        setup: &SelectionSetup,
        trajectories: &[Trajectory],
    ) -> Result<SelectionReply, Refusal> {
        if trajectories.is_empty() {
            return Err(text(SelectError::EmptyData(
                "the request has no trajectory",
            )));
        }
        let mut sel = self.selector(setup, trajectories)?;
        observe_all(&mut sel, trajectories)?;
        let s = sel.select().map_err(text)?;
        Ok(reply_of(&s, &self.name, None, false))
    }

    /// A chunk of open session `id`: all of its trajectories are added, or none.
    fn resume(
        &mut self,
        id: String,
        setup: Option<&SelectionSetup>,
        trajectories: &[Trajectory],
        finish: bool,
        now: Instant,
    ) -> Result<SelectionReply, Refusal> {
        let Some(s) = self.sessions.get_mut(&id, now) else {
            return Err(format!("unknown session {id:?}"));
        };
        if setup.is_some_and(|setup| *setup != s.setup) {
            return Err(format!(
                "session {id:?} is open with another setup (library or parameters); use a new session id"
            ));
        }
        if trajectories.is_empty() && !finish {
            return Err(format!(
                "a chunk of session {id:?} needs at least one trajectory (or finish)"
            ));
        }
        if trajectories.len() > 1 {
            let mut next = s.selector.clone();
            observe_all(&mut next, trajectories)?;
            s.selector = next;
        } else {
            observe_all(&mut s.selector, trajectories)?;
        }
        let result = s.selector.select();
        if finish {
            self.sessions.remove(&id);
        }
        let sel = result.map_err(text)?;
        Ok(reply_of(&sel, &self.name, Some(id), !finish))
    }

    /// The first chunk of session `id`, which opens it (unless it also finishes it).
    fn open(
        &mut self,
        id: String,
        setup: SelectionSetup,
        trajectories: &[Trajectory],
        finish: bool,
        now: Instant,
    ) -> Result<SelectionReply, Refusal> {
        if trajectories.is_empty() {
            return Err(format!(
                "opening session {id:?} needs at least one trajectory"
            ));
        }
        if !finish {
            // Refuse before doing the work.
            self.sessions.check_room()?;
        }
        let mut sel = self.selector(&setup, trajectories)?;
        observe_all(&mut sel, trajectories)?;
        let result = sel.select();
        if !finish {
            // The data is kept even when no abstraction can be fitted yet (as in process).
            self.sessions.insert(id.clone(), setup, sel, now)?;
        }
        let s = result.map_err(text)?;
        Ok(reply_of(&s, &self.name, Some(id), !finish))
    }

    /// A fresh selector for `setup`.
    fn selector(
        &self,
        setup: &SelectionSetup,
        trajectories: &[Trajectory],
    ) -> Result<Selector, Refusal> {
        let (library, spec) = self.library(setup)?;
        let (state_dim, num_actions) =
            shape_of(setup, spec.as_ref(), &library, trajectories).map_err(text)?;
        selector_of(setup, &library, state_dim, num_actions).map_err(text)
    }

    /// The library of `setup`, with the env's spec when it came from one.
    fn library<'s>(
        &self,
        setup: &'s SelectionSetup,
    ) -> Result<(Cow<'s, [Abstraction]>, Option<EnvSpec>), Refusal> {
        match &setup.library {
            LibrarySource::Inline(lib) => Ok((Cow::Borrowed(lib.as_slice()), None)),
            LibrarySource::Env(env) => {
                let name = Name::new("env", env.clone()).map_err(|e| e.to_string())?;
                let key = self.bus.keys().sim_spec(&name);
                let mut spec: EnvSpec = self
                    .bus
                    .get_waiting(&key, self.spec_timeout, self.spec_timeout)
                    .map_err(|e| format!("cannot get the spec of env {env}: {e}"))?;
                if spec.abstractions.is_empty() {
                    return Err(format!("env {env} declares no abstraction library"));
                }
                let lib = std::mem::take(&mut spec.abstractions);
                Ok((Cow::Owned(lib), Some(spec)))
            }
        }
    }
}
