//! Environments whose exact run-time state can be saved and restored, for planning ahead.

use skillbus_sim::Pinball;
use skillbus_sim::pinball::PinballSnapshot;

/// An environment that can go back to an earlier moment exactly: after
/// `restore(&snapshot())`, every step and reset is bit for bit what it would have been.
pub trait Snapshot {
    /// The saved state.
    type State;
    /// Saves the run-time state.
    fn snapshot(&self) -> Self::State;
    /// Returns to a saved state.
    fn restore(&mut self, state: &Self::State);
}

impl Snapshot for Pinball {
    type State = PinballSnapshot;

    fn snapshot(&self) -> PinballSnapshot {
        Pinball::snapshot(self)
    }

    fn restore(&mut self, state: &PinballSnapshot) {
        Pinball::restore(self, state);
    }
}
