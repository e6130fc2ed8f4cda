//! Ranking a library on trajectories through the service (`skillbus abstraction select`): in
//! one request, or streamed trajectory by trajectory in a session; either waits for a service
//! to be reachable.

use std::time::Duration;

use skillbus_bus::Bus;
use skillbus_bus::msg::{SelectionReply, SelectionSetup, Trajectory};

use super::client::{ClientError, RemoteSession, select_once, until_served};

/// Why a selection through the service failed, and at which step.
#[derive(Debug, thiserror::Error)]
pub enum SelectionFailed {
    #[error("trajectory {index} of {of} ({id:?})")]
    Trajectory {
        index: usize,
        of: usize,
        id: String,
        #[source]
        source: Box<ClientError>,
    },
    #[error("finishing the session")]
    Finish(#[source] Box<ClientError>),
    #[error("abstraction selection")]
    Once(#[source] Box<ClientError>),
}

/// The service's ranking of `setup`'s library on `trajectories`, each request given `timeout`;
/// with `stream`, sent one by one in a session, `on_progress` getting the reply after each.
pub fn select(
    bus: &Bus,
    setup: SelectionSetup,
    trajectories: &[Trajectory],
    timeout: Duration,
    stream: bool,
    mut on_progress: impl FnMut(&SelectionReply),
) -> Result<SelectionReply, SelectionFailed> {
    if !stream {
        return until_served(timeout, || {
            select_once(bus, setup.clone(), trajectories.to_vec(), timeout)
        })
        .map_err(|e| SelectionFailed::Once(Box::new(e)));
    }
    let n = trajectories.len();
    let mut session = RemoteSession::new(bus, setup, timeout);
    for (i, t) in trajectories.iter().enumerate() {
        let r = until_served(timeout, || session.add_reply(t)).map_err(|source| {
            SelectionFailed::Trajectory {
                index: i + 1,
                of: n,
                id: t.id.clone(),
                source: Box::new(source),
            }
        })?;
        on_progress(&r);
    }
    session
        .finish()
        .map_err(|e| SelectionFailed::Finish(Box::new(e)))
}
