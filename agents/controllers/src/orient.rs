//! The orientation controller: turns on the spot away from where the robot faces and towards
//! the point its next navigation starts for (seed §6.1.1; not learned, not segmented).

use nalgebra::Vector2;

use crate::drive::{DriveGains, turn_to, wrap};
use crate::status::{Status, wheels};
use crate::view::RobotView;

/// Heading error at which the robot counts as facing its target, rad.
pub const FACING: f64 = 0.05;

/// Turns on the spot to face a point.
#[derive(Debug, Clone, PartialEq)]
pub struct Orient {
    pub toward: Vector2<f64>,
}

impl Orient {
    pub fn step(&mut self, view: &RobotView, state: &[f64]) -> Status {
        let pose = view.pose(state);
        let d = self.toward - pose.position;
        if d.norm() < 0.05 {
            return Status::Done;
        }
        let heading = libm::atan2(d.y, d.x);
        if wrap(heading - pose.heading).abs() < FACING {
            return Status::Done;
        }
        let (l, r) = turn_to(&pose, heading, &DriveGains::default(), view.wheel_speed);
        Status::Running(wheels(l, r))
    }
}
