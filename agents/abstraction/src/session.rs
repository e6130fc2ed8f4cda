//! A selection session: the trajectories of one new skill go in, one at a time, and the
//! selection over everything seen so far comes out. Learners code against
//! [`SelectionSession`]; [`LocalSession`] runs the selector in process, and the bus client of
//! `skillbus serve abstraction` runs it in another process.

use skillbus_wire::msg::Trajectory;

use crate::error::SelectError;
use crate::ranking::Selection;
use crate::selector::Selector;

/// Why a session could not give a selection.
#[derive(Debug, thiserror::Error)]
pub enum SessionError {
    /// The selection itself refused (bad data, nothing fittable…).
    #[error(transparent)]
    Select(#[from] SelectError),
    /// The session lives in another process and the exchange with it failed.
    #[error("selection service: {0}")]
    Remote(String),
}

/// One skill's selection, fed trajectory by trajectory.
pub trait SelectionSession: Send {
    /// Adds a finished trajectory (full states, as the environment gives them) and returns the
    /// selection over every trajectory added so far.
    ///
    /// # Errors
    /// A malformed trajectory (nothing is added then), or no abstraction can be fitted yet, or
    /// the remote side failed.
    fn add(&mut self, trajectory: &Trajectory) -> Result<Selection, SessionError>;
}

/// A session served in process by a [`Selector`].
#[derive(Debug, Clone)]
pub struct LocalSession {
    selector: Selector,
}

impl LocalSession {
    /// A session over `selector` (usually fresh).
    pub fn new(selector: Selector) -> Self {
        LocalSession { selector }
    }

    /// The selector, with every trajectory added so far.
    pub fn selector(&self) -> &Selector {
        &self.selector
    }
}

impl SelectionSession for LocalSession {
    fn add(&mut self, trajectory: &Trajectory) -> Result<Selection, SessionError> {
        self.selector.observe_trajectory(trajectory)?;
        Ok(self.selector.select()?)
    }
}
