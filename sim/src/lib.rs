//! skillbus-sim: simulators behind the [`skillbus_wire::Env`] trait.
//!
//! [`pinball`] is the Pinball domain with the reference physics; [`playroom`] is the Continuous
//! Playroom of chapter 4 with its task features and abstraction library; [`redroom`] is the
//! Red Room of chapter 6 on rapier2d. Simulators do no I/O besides
//! reading configuration files; their steps are deterministic and never fail for valid input.

mod episode;
pub mod pinball;
pub mod playroom;
pub mod redroom;

pub use pinball::{Pinball, PinballConfig, PinballOptions, Rules};
pub use playroom::{Playroom, PlayroomOptions};
pub use redroom::{RedRoom, RedRoomOptions};
