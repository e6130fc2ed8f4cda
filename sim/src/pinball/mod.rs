//! Pinball (seed §3.3): Konidaris's domain with the reference physics of DESIGN.md §6.
//!
//! [`PinballConfig`] parses the table format, [`Pinball`] is the [`skillbus_wire::Env`], and
//! [`physics::step`] is the step itself, which reproduces the golden trajectories of
//! `data/pinball/golden/` bit for bit under both [`Rules`].

mod config;
mod env;
mod geometry;
pub mod numerics;
pub mod physics;

pub use config::{ConfigError, ConfigErrorKind, PinballConfig, builtin_names};
pub use env::{GOAL_REWARD, Pinball, PinballOptions, PinballSnapshot};
pub use geometry::Table;
pub use physics::{Ball, Rules, Thrust};
