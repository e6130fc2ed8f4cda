//! The visual scan: one full turn on the spot, noting every feature that comes into sight.

use crate::drive::{DriveGains, mix, wrap};
use crate::status::{Status, wheels};
use crate::view::RobotView;

/// Angular speed of a scan, rad/s.
pub const SCAN_SPEED: f64 = 0.6;

/// Turns once round on the spot, recording the features it sees.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Scan {
    last_heading: Option<f64>,
    turned: f64,
    seen: Vec<String>,
}

impl Scan {
    pub fn new() -> Scan {
        Scan::default()
    }

    /// Features seen so far (in the order first seen).
    pub fn seen(&self) -> &[String] {
        &self.seen
    }

    pub fn step(&mut self, view: &RobotView, state: &[f64]) -> Status {
        for f in &view.features {
            if f.visible(state) && !self.seen.contains(&f.name) {
                self.seen.push(f.name.clone());
            }
        }
        let heading = view.pose(state).heading;
        if let Some(last) = self.last_heading {
            self.turned += wrap(heading - last);
        }
        self.last_heading = Some(heading);
        let left = 2.0 * std::f64::consts::PI - self.turned;
        if left <= 0.02 {
            return Status::Done;
        }
        let gains = DriveGains::default();
        // Slow down over the last part of the turn so the robot stops where it began.
        let w = SCAN_SPEED.min(gains.turn * left);
        let (l, r) = mix(0.0, w, &gains, view.wheel_speed);
        Status::Running(wheels(l, r))
    }
}
