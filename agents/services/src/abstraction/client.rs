//! Clients of `skillbus serve abstraction`: [`select_once`] ranks a library on some
//! trajectories in one query; [`RemoteSession`] is a [`SelectionSession`] whose selector lives
//! in the service, fed one trajectory per chunk under a session id.

use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Duration;

use skillbus_bus::msg::{SelectionReply, SelectionRequest, SelectionSetup, Trajectory};
use skillbus_bus::{Bus, BusError};

use skillbus_abstraction::Selection;
use skillbus_abstraction::session::{SelectionSession, SessionError};
use skillbus_abstraction::wire::selection_of;

/// Why a selection request failed.
#[derive(Debug, thiserror::Error)]
pub enum ClientError {
    #[error(
        "no abstraction-selection service answers on {key} (is `skillbus serve abstraction` running on this namespace and network?)"
    )]
    NoService { key: String },
    /// The service refused the request; `message` says why.
    #[error("{message}")]
    Refused { key: String, message: String },
    #[error(transparent)]
    Bus(#[from] BusError),
}

impl ClientError {
    /// The service's reason, when it refused.
    pub fn refusal(&self) -> Option<&str> {
        match self {
            ClientError::Refused { message, .. } => Some(message),
            _ => None,
        }
    }
}

fn refused(key: &str, e: BusError) -> ClientError {
    match e {
        BusError::Remote { key, message } => ClientError::Refused { key, message },
        BusError::NoResponder { .. } => ClientError::NoService {
            key: key.to_owned(),
        },
        other => ClientError::Bus(other),
    }
}

/// Sends any request to the service and returns its reply.
pub fn request(
    bus: &Bus,
    req: &SelectionRequest,
    timeout: Duration,
) -> Result<SelectionReply, ClientError> {
    let key = bus.keys().abstraction_select();
    bus.query::<SelectionRequest, SelectionReply>(&key, req, timeout)
        .map_err(|e| refused(&key, e))
}

/// Ranks `setup`'s library on `trajectories` (one-shot, no session).
pub fn select_once(
    bus: &Bus,
    setup: SelectionSetup,
    trajectories: Vec<Trajectory>,
    timeout: Duration,
) -> Result<SelectionReply, ClientError> {
    request(
        bus,
        &SelectionRequest {
            session: None,
            setup: Some(setup),
            trajectories,
            finish: false,
        },
        timeout,
    )
}

/// Retries `f` while no service is reachable yet (routes to a just-joined session take a
/// moment), for up to `timeout`.
pub fn until_served<T>(
    timeout: Duration,
    mut f: impl FnMut() -> Result<T, ClientError>,
) -> Result<T, ClientError> {
    let deadline = std::time::Instant::now() + timeout;
    loop {
        match f() {
            Err(ClientError::NoService { .. }) if std::time::Instant::now() < deadline => {
                std::thread::sleep(Duration::from_millis(50));
            }
            other => return other,
        }
    }
}

/// A selection session held by a service: the setup travels with the chunks until a service
/// has answered (and so holds the session); later chunks go to every service and the one that
/// answered first replies (the others do not know the id). Session ids are this bus session's
/// id and a counter, so they are unique on the bus.
#[derive(Debug)]
pub struct RemoteSession {
    bus: Bus,
    id: String,
    setup: SelectionSetup,
    service: Option<String>,
    timeout: Duration,
}

impl RemoteSession {
    /// A session over `setup`; nothing is sent until the first trajectory. `timeout` bounds
    /// every chunk's round trip.
    pub fn new(bus: &Bus, setup: SelectionSetup, timeout: Duration) -> RemoteSession {
        static NEXT: AtomicU64 = AtomicU64::new(0);
        let id = format!("{}-{}", bus.zid(), NEXT.fetch_add(1, Ordering::Relaxed));
        RemoteSession {
            bus: bus.clone(),
            id,
            setup,
            service: None,
            timeout,
        }
    }

    pub fn id(&self) -> &str {
        &self.id
    }

    /// The service holding the session, once one has answered.
    pub fn service(&self) -> Option<&str> {
        self.service.as_deref()
    }

    /// Sends `trajectories` as one chunk (all added or none); with `finish`, the service
    /// closes the session after answering.
    pub fn send(
        &mut self,
        trajectories: Vec<Trajectory>,
        finish: bool,
    ) -> Result<SelectionReply, ClientError> {
        let key = self.bus.keys().abstraction_select();
        let req = SelectionRequest {
            session: Some(self.id.clone()),
            setup: self.service.is_none().then(|| self.setup.clone()),
            trajectories,
            finish,
        };
        let reply = match &self.service {
            None => request(&self.bus, &req, self.timeout)?,
            Some(holder) => {
                let replies = self.bus.gather::<SelectionRequest, SelectionReply>(
                    &key,
                    Some(&req),
                    self.timeout,
                )?;
                let mut errors = Vec::new();
                let mut found = None;
                for r in replies {
                    match r.result {
                        Ok(reply) if reply.service == *holder => found = Some(reply),
                        Ok(_) => {}
                        Err(e) if e == "Timeout" => {}
                        Err(e) => errors.push(e),
                    }
                }
                match found {
                    Some(reply) => reply,
                    None => {
                        // The holder's reason first: the others only say they do not know it.
                        errors.sort_by_key(|e| e.starts_with("unknown session"));
                        return Err(match errors.into_iter().next() {
                            Some(message) => ClientError::Refused { key, message },
                            None => ClientError::NoService { key },
                        });
                    }
                }
            }
        };
        if self.service.is_none() {
            self.service = Some(reply.service.clone());
        }
        Ok(reply)
    }

    /// Adds one trajectory and returns the service's reply.
    pub fn add_reply(&mut self, trajectory: &Trajectory) -> Result<SelectionReply, ClientError> {
        self.send(vec![trajectory.clone()], false)
    }

    /// Closes the session and returns the selection over everything it was given.
    pub fn finish(mut self) -> Result<SelectionReply, ClientError> {
        self.send(Vec::new(), true)
    }
}

impl SelectionSession for RemoteSession {
    fn add(&mut self, trajectory: &Trajectory) -> Result<Selection, SessionError> {
        let reply = self
            .add_reply(trajectory)
            .map_err(|e| SessionError::Remote(e.to_string()))?;
        Ok(selection_of(&reply)?)
    }
}
