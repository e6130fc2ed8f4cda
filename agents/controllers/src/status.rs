//! What a controller says after each step: the action to apply, or that it finished or
//! failed (and why); and the motor modality it drives, which CST treats as a changepoint.

/// The robot's action: `[left wheel, right wheel, endpoint dx, dy, dz]`.
pub type Command = [f64; 5];

/// Which motors a controller drives (seed §5.4: a switch of modality is a changepoint). Scans
/// and orientation are not learned or segmented (seed §6.1.1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Modality {
    Scan,
    Orient,
    Wheels,
    Endpoint,
}

impl Modality {
    pub fn name(self) -> &'static str {
        match self {
            Modality::Scan => "scan",
            Modality::Orient => "orient",
            Modality::Wheels => "wheels",
            Modality::Endpoint => "endpoint",
        }
    }

    /// Whether steps of this modality belong in the trajectories skills are learned from.
    pub fn segmented(self) -> bool {
        matches!(self, Modality::Wheels | Modality::Endpoint)
    }
}

/// Why a controller gave up.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum Failure {
    #[error("the room has no feature `{0}`")]
    UnknownFeature(String),
    #[error("`{0}` is not in sight")]
    NotVisible(String),
    #[error("the robot made no progress for {0} s (blocked)")]
    Stuck(u32),
    #[error("the controller did not finish within {0} s")]
    Timeout(u32),
    #[error("the endpoint cannot reach its target (it stopped {0} mm short)")]
    Unreachable(u32),
}

/// A controller's answer for one step.
#[derive(Debug, Clone, PartialEq)]
pub enum Status {
    /// Apply this command and call again.
    Running(Command),
    /// The controller reached its goal; no command this step.
    Done,
    Failed(Failure),
}

/// A command that drives the wheels only.
pub fn wheels(l: f64, r: f64) -> Command {
    [l, r, 0.0, 0.0, 0.0]
}
