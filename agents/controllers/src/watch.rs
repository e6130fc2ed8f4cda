//! Progress and time limits: a controller fails when the robot has not moved (or turned) for
//! a while, or when it has run too long.

use crate::status::Failure;
use crate::view::Pose;

/// Seconds without progress before a controller counts as stuck.
pub const STUCK_AFTER: f64 = 3.0;

/// Watches the pose for progress and the clock for a limit.
#[derive(Debug, Clone, PartialEq)]
pub struct Watch {
    limit: f64,
    elapsed: f64,
    mark: Option<(Pose, f64)>,
}

impl Watch {
    pub fn new(limit: f64) -> Watch {
        Watch {
            limit,
            elapsed: 0.0,
            mark: None,
        }
    }

    /// Advances by `dt` with the robot at `pose`; `Err` once stuck or over time.
    pub fn tick(&mut self, pose: Pose, dt: f64) -> Result<(), Failure> {
        self.elapsed += dt;
        if self.elapsed > self.limit {
            return Err(Failure::Timeout(self.limit as u32));
        }
        match self.mark {
            None => self.mark = Some((pose, self.elapsed)),
            Some((mark, at)) => {
                let moved = (pose.position - mark.position).norm() > 0.01
                    || crate::drive::wrap(pose.heading - mark.heading).abs() > 0.02;
                if moved {
                    self.mark = Some((pose, self.elapsed));
                } else if self.elapsed - at > STUCK_AFTER {
                    return Err(Failure::Stuck(STUCK_AFTER as u32));
                }
            }
        }
        Ok(())
    }
}
