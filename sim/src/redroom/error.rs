//! Errors of a room description: the file, the 1-based line and column of the offending table
//! or token, and what was wrong.

use std::fmt;

/// A room description that cannot be built, and where.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub struct RoomError {
    /// The file name (or `<builtin NAME>`, or what the caller passed to [`super::Room::parse`]).
    pub file: String,
    /// 1-based line and column; `None` for whole-file problems.
    pub at: Option<(usize, usize)>,
    pub kind: RoomErrorKind,
}

impl fmt::Display for RoomError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.at {
            Some((line, column)) => write!(f, "{}:{line}:{column}: {}", self.file, self.kind),
            None => write!(f, "{}: {}", self.file, self.kind),
        }
    }
}

/// What was wrong with a room description.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RoomErrorKind {
    /// Not TOML, an unknown key, a missing key or a value of the wrong type (the TOML reader's
    /// own message).
    #[error("{0}")]
    Syntax(String),
    /// A length, width, height or angle that must be positive (or finite) is not.
    #[error("{what} must be {must}, found {value}")]
    BadValue {
        what: String,
        must: &'static str,
        value: f64,
    },
    /// Two walls, doors or objects share a name (names are the room's state bits).
    #[error("the name `{0}` is used twice")]
    DuplicateName(String),
    /// An object or a door names a wall that does not exist, or lies beyond its ends or in a
    /// door's gap.
    #[error("`{name}` is on no wall: {why}")]
    OnNoWall { name: String, why: String },
    /// Two objects' contact regions overlap, so one touch could actuate both.
    #[error("objects `{0}` and `{1}` overlap: their centroids are {2:.3} m apart")]
    Overlap(String, String, f64),
    /// With the door closed its two sides still connect, so it shuts nothing off.
    #[error("door `{0}` closes nothing: with it shut, its two sides still connect around it")]
    ClosesNothing(String),
    /// A rule names a bit (an object or a door) that does not exist.
    #[error("`{object}` {field} `{name}`, which is no object or door of the room")]
    UnknownBit {
        object: String,
        field: &'static str,
        name: String,
    },
    /// An object type other than `button`, `switch`, `handle` or `lever`.
    #[error(
        "unknown object type `{0}`: expected `button`, `switch`, `handle` or `lever` (a handle)"
    )]
    UnknownType(String),
    /// No object ends the episode.
    #[error("no object has `goal = true`, so no episode could end")]
    NoGoal,
    /// The start region leaves no room for the robot.
    #[error("the start region {0}")]
    BadStart(String),
}
