//! The wire `Env` trait over the bus: [`RemoteEnv`] implements it by queries to a simulator
//! process, and [`serve_env`] exposes any `Env` on the bus.

mod remote;
mod serve;

pub use remote::RemoteEnv;
pub use serve::{ServedEnv, serve_env, serve_until};
pub use skillbus_wire::env::{Env, EnvError};

/// The bus failure inside `err`, when a [`RemoteEnv`] call failed on the transport.
pub fn bus_error(err: &EnvError) -> Option<&crate::BusError> {
    match err {
        EnvError::Transport(e) => e.downcast_ref(),
        _ => None,
    }
}
