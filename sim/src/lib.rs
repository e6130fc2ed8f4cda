//! skillbus-sim: simulators behind the [`skillbus_wire::Env`] trait.
//!
//! [`pinball`] is the Pinball domain with the reference physics; [`playroom`] is the Continuous
//! Playroom of chapter 4 with its task features and abstraction library. Simulators do no I/O besides
//! reading configuration files; their steps are deterministic and never fail for valid input.

mod episode;
pub mod pinball;
pub mod playroom;

pub use pinball::{Pinball, PinballConfig, PinballOptions, Rules};
pub use playroom::{Playroom, PlayroomOptions};
