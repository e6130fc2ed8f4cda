//! Navigate to a feature (seed §6.1.1): first drive onto the feature's normal (align), then
//! turn to face it and approach it along the normal, stopping at a fixed distance from its
//! wall facing it squarely, so the robot is placed to manipulate it. For a door's entrance the
//! approach drives through the door instead.
//!
//! The law is the unicycle's turn-then-drive with steering ([`crate::drive`]), with speeds
//! planned to stop within the acceleration limit; a short-horizon QP (MPC) was not needed: the
//! law reaches every pose the tasks need from every start tried (see the Red Room tests).

use nalgebra::Vector2;

use crate::drive::{DriveGains, go_to, turn_to, wrap};
use crate::status::{Failure, Status, wheels};
use crate::view::{FeatureView, RobotView};
use crate::watch::Watch;

/// Distance from the wall the robot stops at in front of an object, m.
pub const STANDOFF: f64 = 0.5;
/// How far past an entrance the robot drives, m.
pub const THROUGH: f64 = 0.8;
/// Nearest and farthest distance from the wall of the point where the robot joins the normal.
pub const ALIGN_RANGE: (f64, f64) = (0.9, 2.0);
/// Position tolerance at the end of a phase, m.
pub const REACHED: f64 = 0.04;
/// Heading tolerance when facing the feature, rad.
pub const SQUARE: f64 = 0.03;
/// Longest a navigation may take, s.
pub const LIMIT: f64 = 120.0;

/// The phase a navigation is in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    /// Driving onto the feature's normal.
    Align,
    /// Turning on the normal to face the feature.
    Turn,
    /// Driving along the normal to the stand-off point (or through the entrance).
    Approach,
}

/// Drives to a feature.
#[derive(Debug, Clone, PartialEq)]
pub struct Navigate {
    pub target: String,
    phase: Phase,
    align: Option<Vector2<f64>>,
    watch: Watch,
}

/// Where the robot joins `f`'s normal from `position`: at its current distance from the wall,
/// kept within [`ALIGN_RANGE`].
pub fn align_point(f: &FeatureView, position: Vector2<f64>) -> Vector2<f64> {
    let along = (position - f.position).dot(&f.normal);
    f.position + f.normal * along.clamp(ALIGN_RANGE.0, ALIGN_RANGE.1)
}

/// Where a navigation to `f` ends.
pub fn goal_point(f: &FeatureView) -> Vector2<f64> {
    if f.kind == "entrance" {
        f.position - f.normal * THROUGH
    } else {
        f.position + f.normal * STANDOFF
    }
}

impl Navigate {
    pub fn new(target: impl Into<String>) -> Navigate {
        Navigate {
            target: target.into(),
            phase: Phase::Align,
            align: None,
            watch: Watch::new(LIMIT),
        }
    }

    pub fn phase(&self) -> Phase {
        self.phase
    }

    pub fn step(&mut self, view: &RobotView, state: &[f64], dt: f64) -> Status {
        let Some(f) = view.feature(&self.target) else {
            return Status::Failed(Failure::UnknownFeature(self.target.clone()));
        };
        let pose = view.pose(state);
        if let Err(failure) = self.watch.tick(pose, dt) {
            return Status::Failed(failure);
        }
        let gains = DriveGains::default();
        let limit = view.wheel_speed;
        let facing = libm::atan2(-f.normal.y, -f.normal.x);
        let align = *self
            .align
            .get_or_insert_with(|| align_point(f, pose.position));
        loop {
            let command = match self.phase {
                Phase::Align => {
                    if (align - pose.position).norm() < REACHED {
                        self.phase = Phase::Turn;
                        continue;
                    }
                    go_to(&pose, align, &gains, limit)
                }
                Phase::Turn => {
                    if wrap(facing - pose.heading).abs() < SQUARE {
                        self.phase = Phase::Approach;
                        continue;
                    }
                    turn_to(&pose, facing, &gains, limit)
                }
                Phase::Approach => {
                    let goal = goal_point(f);
                    let left = (goal - pose.position).dot(&-f.normal);
                    if left < REACHED / 2.0 {
                        if wrap(facing - pose.heading).abs() < SQUARE {
                            return Status::Done;
                        }
                        turn_to(&pose, facing, &gains, limit)
                    } else {
                        // Steer for a point on the normal a little ahead, so the robot
                        // stays on the normal as it closes in.
                        let ahead = goal + f.normal * (left - 0.3).max(0.0);
                        let carrot = if left > 0.3 { ahead } else { goal };
                        go_to(&pose, carrot, &gains, limit)
                    }
                }
            };
            return Status::Running(wheels(command.0, command.1));
        }
    }
}
