//! The endpoint controllers (seed §6.1.1): move the arm's endpoint to one of seven positions,
//! withdrawn (the rest pose, from which the robot may drive) or relative to the target
//! feature's centroid: extended (just in front of it), then extended and moved left, right,
//! up, down, or outwards (into the object).

use nalgebra::{Vector2, Vector3};

use crate::status::{Failure, Status};
use crate::view::RobotView;

/// The rest pose in the torso's frame (forward, left, up): the robot model's `withdrawn`.
pub const WITHDRAWN: [f64; 3] = [0.15, 0.0, 0.6];
/// How far out from the centroid the extended position is, m (outside a button's contact
/// region, inside a handle's).
pub const EXTENDED: f64 = 0.15;
/// How far out from the centroid the outwards position is, m (the endpoint's ball against
/// the wall).
pub const OUTWARDS: f64 = 0.025;
/// How far the left, right, up and down positions are from the extended one, m.
pub const OFFSET: f64 = 0.12;
/// Gain of the endpoint's position loop, 1/s.
pub const GAIN: f64 = 1.5;
/// Distance at which the endpoint has arrived, m.
pub const ARRIVED: f64 = 0.008;
/// Seconds without 2 mm of progress after which the move ends (done within 3 cm, else
/// failed).
pub const STALL: f64 = 1.5;

/// The seven endpoint positions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum EndpointTarget {
    Withdrawn,
    Extended,
    Left,
    Right,
    Up,
    Down,
    Outwards,
}

impl EndpointTarget {
    pub const ALL: [EndpointTarget; 7] = [
        EndpointTarget::Withdrawn,
        EndpointTarget::Extended,
        EndpointTarget::Left,
        EndpointTarget::Right,
        EndpointTarget::Up,
        EndpointTarget::Down,
        EndpointTarget::Outwards,
    ];

    pub fn name(self) -> &'static str {
        match self {
            EndpointTarget::Withdrawn => "withdrawn",
            EndpointTarget::Extended => "extended",
            EndpointTarget::Left => "left",
            EndpointTarget::Right => "right",
            EndpointTarget::Up => "up",
            EndpointTarget::Down => "down",
            EndpointTarget::Outwards => "outwards",
        }
    }

    pub fn from_name(name: &str) -> Option<EndpointTarget> {
        EndpointTarget::ALL.into_iter().find(|t| t.name() == name)
    }
}

/// Moves the endpoint to a position.
#[derive(Debug, Clone, PartialEq)]
pub struct MoveEndpoint {
    pub target: EndpointTarget,
    /// The feature the position is relative to (unused when withdrawing).
    pub feature: Option<String>,
    /// An explicit goal in the feature's frame (along its normal, along its wall, height above
    /// its centroid: the endpoint variables of the state), overriding `target`'s position.
    pub offset: Option<[f64; 3]>,
    best: f64,
    since_best: f64,
}

impl MoveEndpoint {
    pub fn new(target: EndpointTarget, feature: Option<String>) -> MoveEndpoint {
        MoveEndpoint {
            target,
            feature,
            offset: None,
            best: f64::INFINITY,
            since_best: 0.0,
        }
    }

    /// Moves to `offset` in `feature`'s frame (the `{f}.endpoint_n/_t/_z` variables).
    pub fn to_offset(feature: &str, offset: [f64; 3]) -> MoveEndpoint {
        MoveEndpoint {
            offset: Some(offset),
            ..MoveEndpoint::new(EndpointTarget::Extended, Some(feature.to_owned()))
        }
    }

    pub fn withdraw() -> MoveEndpoint {
        MoveEndpoint::new(EndpointTarget::Withdrawn, None)
    }

    /// The target in the torso's frame for the robot in `state`.
    pub fn goal(&self, view: &RobotView, state: &[f64]) -> Result<Vector3<f64>, Failure> {
        if self.target == EndpointTarget::Withdrawn && self.offset.is_none() {
            return Ok(Vector3::from(WITHDRAWN));
        }
        let name = self.feature.clone().unwrap_or_default();
        let f = view.feature(&name).ok_or(Failure::UnknownFeature(name))?;
        if let Some([on, ot, oz]) = self.offset {
            let p = f.position + f.normal * on + f.tangent() * ot;
            let local = view.pose(state).to_local(p);
            return Ok(Vector3::new(local.x, local.y, f.height + oz));
        }
        // The robot's left when it faces the wall.
        let (n, left) = (f.normal, -f.tangent());
        let (out, along, up) = match self.target {
            EndpointTarget::Withdrawn | EndpointTarget::Extended => (EXTENDED, 0.0, 0.0),
            EndpointTarget::Left => (EXTENDED, OFFSET, 0.0),
            EndpointTarget::Right => (EXTENDED, -OFFSET, 0.0),
            EndpointTarget::Up => (EXTENDED, 0.0, OFFSET),
            EndpointTarget::Down => (EXTENDED, 0.0, -OFFSET),
            EndpointTarget::Outwards => (OUTWARDS, 0.0, 0.0),
        };
        let p: Vector2<f64> = f.position + n * out + left * along;
        let local = view.pose(state).to_local(p);
        Ok(Vector3::new(local.x, local.y, f.height + up))
    }

    pub fn step(&mut self, view: &RobotView, state: &[f64], dt: f64) -> Status {
        let goal = match self.goal(view, state) {
            Ok(g) => g,
            Err(f) => return Status::Failed(f),
        };
        let error = goal - view.endpoint(state);
        let dist = error.norm();
        if dist < ARRIVED {
            return Status::Done;
        }
        if dist < self.best - 0.002 {
            self.best = dist;
            self.since_best = 0.0;
        } else {
            self.since_best += dt;
            if self.since_best > STALL {
                return if dist < 0.03 {
                    Status::Done
                } else {
                    Status::Failed(Failure::Unreachable((dist * 1000.0) as u32))
                };
            }
        }
        let s = view.endpoint_speed;
        let v = (error * GAIN).map(|c| c.clamp(-s, s));
        Status::Running([0.0, 0.0, v.x, v.y, v.z])
    }
}
