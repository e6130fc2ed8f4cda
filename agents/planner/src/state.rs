//! The abstract task state of seed §6.1.2.1, `(room bits, robot position, endpoint position)`,
//! and the task-level actions: navigate to a feature, move the endpoint, run an acquired skill.

use skillbus_controllers::EndpointTarget;

/// Where the robot is: not at any feature (where it started, or after a failed navigation),
/// or in front of (for an entrance: through) feature `f` of the room.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Position {
    Free,
    At(u16),
}

/// The abstract state: the room's bits (bit i = the room's i-th bit), the robot's position and
/// its endpoint's position.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct TaskState {
    pub bits: u32,
    pub position: Position,
    pub endpoint: EndpointTarget,
}

/// A task-level action.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum TaskAction {
    /// Orient, navigate to feature `f`.
    Navigate(u16),
    /// Move the endpoint to a position relative to the feature the robot is at.
    Endpoint(u8),
    /// Run acquired skill `k` (an index into the agent's skills).
    Skill(u16),
}

impl TaskAction {
    pub fn endpoint(t: EndpointTarget) -> TaskAction {
        TaskAction::Endpoint(
            EndpointTarget::ALL
                .iter()
                .position(|e| *e == t)
                .unwrap_or(0) as u8,
        )
    }

    /// The endpoint target of an `Endpoint` action.
    pub fn endpoint_target(self) -> Option<EndpointTarget> {
        match self {
            TaskAction::Endpoint(i) => EndpointTarget::ALL.get(usize::from(i)).copied(),
            _ => None,
        }
    }

    /// A basic manipulation action (moving the endpoint relative to an object), which starts
    /// at a cost of three hours once skills are available (seed §6.1.1).
    pub fn is_manipulation(self) -> bool {
        self.endpoint_target()
            .is_some_and(|t| t != EndpointTarget::Withdrawn)
    }
}

/// Endpoint moves available from `from` (seed §6.1.2.1): from withdrawn only extending; from
/// extended any of the five moves or withdrawing; from a moved position withdrawing or back to
/// extended. The order breaks ties between equal values.
pub fn endpoint_moves(from: EndpointTarget) -> Vec<EndpointTarget> {
    use EndpointTarget::*;
    match from {
        Withdrawn => vec![Extended],
        Extended => vec![Left, Right, Up, Down, Outwards, Withdrawn],
        Left | Right | Up | Down | Outwards => vec![Withdrawn, Extended],
    }
}
