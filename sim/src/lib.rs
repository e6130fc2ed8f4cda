//! skillbus-sim: simulators behind the [`skillbus_bus::Env`] trait.
//!
//! [`pinball`] is the Pinball domain with the reference physics. Simulators do no I/O besides
//! reading configuration files; their steps are deterministic and never fail for valid input.

pub mod pinball;

pub use pinball::{Pinball, PinballConfig, PinballOptions, Rules};
