//! The Red Room (seed §6.1): a top-view room on rapier2d with walls, doors and typed objects,
//! and a differential-drive robot with one arm endpoint that actuates objects by contact.
//!
//! * [`room`]: the room description (TOML) and its checks; [`builtin`] has the seed's tasks;
//! * [`robot`]: the robot's dimensions and limits;
//! * [`world`]: the bodies on rapier2d and the control step by phase;
//! * [`rules`]: which touches actuate an object and what that does to the room's bits;
//! * [`perception`]: ray-cast visibility and the per-feature variables, with noise;
//! * [`layout`]: the state vector, the features and the abstraction library;
//! * [`env`]: [`RedRoom`], the [`skillbus_wire::Env`].

mod connect;
pub mod env;
pub mod error;
pub mod layout;
pub mod perception;
pub mod robot;
pub mod room;
pub mod rules;
pub mod world;

pub use env::{Noise, RedRoom, RedRoomOptions};
pub use error::{RoomError, RoomErrorKind};
pub use layout::{FeatureGeom, Layout};
pub use robot::RobotModel;
pub use room::{ObjectKind, Room};
pub use world::Pose;

/// The built-in rooms: the seed's two tasks.
const BUILTINS: &[(&str, &str)] = &[
    ("task1", include_str!("../../data/redroom/task1.toml")),
    ("task2", include_str!("../../data/redroom/task2.toml")),
];

/// Names of the built-in rooms.
pub fn builtin_names() -> Vec<&'static str> {
    BUILTINS.iter().map(|(n, _)| *n).collect()
}

/// A built-in room by name (`task1`, `task2`; `1` and `2` also work).
pub fn builtin(name: &str) -> Option<Room> {
    let name = match name {
        "1" => "task1",
        "2" => "task2",
        other => other,
    };
    let (n, text) = BUILTINS.iter().find(|(n, _)| *n == name)?;
    Room::parse(text, &format!("<builtin {n}>")).ok()
}

/// A room by built-in name or file path: a built-in first, else the file's contents.
///
/// # Errors
/// The file cannot be read (the error names it), or its description is bad.
pub fn load(name_or_path: &str) -> Result<Room, RoomError> {
    if let Some(room) = builtin(name_or_path) {
        return Ok(room);
    }
    let text = std::fs::read_to_string(name_or_path).map_err(|e| RoomError {
        file: name_or_path.to_owned(),
        at: None,
        kind: RoomErrorKind::Syntax(format!(
            "{e} (and not a built-in room: {})",
            builtin_names().join(", ")
        )),
    })?;
    Room::parse(&text, name_or_path)
}
