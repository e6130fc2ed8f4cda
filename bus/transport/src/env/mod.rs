//! The wire `Env` trait over the bus: [`RemoteEnv`] implements it by queries to a simulator
//! process (or as one slot of a [`VecEnv`]), and [`serve_env`]/[`serve_envs`] expose any `Env`, or
//! many as one vector environment, on the bus.

mod remote;
mod serve;
mod vector;

pub use remote::RemoteEnv;
pub use serve::{ServeStats, ServedEnv, serve_env, serve_envs, serve_until};
pub use skillbus_wire::env::{Env, EnvError};
pub use vector::VecEnv;

/// The bus failure inside `err`, when a [`RemoteEnv`] call failed on the transport.
pub fn bus_error(err: &EnvError) -> Option<&crate::BusError> {
    match err {
        EnvError::Transport(e) => e.downcast_ref(),
        _ => None,
    }
}
