//! The base's control laws, shared by every wheel controller: turn on the spot, and go to a
//! point (turn towards it, then drive with steering), both as wheel speeds within the limit
//! and slowing so the acceleration limit can stop the robot at the target.

use nalgebra::Vector2;

use crate::view::Pose;

/// Wheel speeds (left, right), m/s.
pub type Wheels = (f64, f64);

/// Gains and tolerances of the laws.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriveGains {
    /// Angular speed per radian of heading error, 1/s.
    pub turn: f64,
    /// Forward speed per metre of distance, 1/s.
    pub forward: f64,
    /// Heading error above which the robot turns on the spot before driving, rad.
    pub turn_first: f64,
    /// Deceleration the laws plan with, m/s² (below the robot's limit).
    pub decel: f64,
    /// Distance between the wheels, m.
    pub track: f64,
}

impl Default for DriveGains {
    fn default() -> DriveGains {
        DriveGains {
            turn: 1.5,
            forward: 0.8,
            turn_first: 0.35,
            decel: 0.4,
            track: 0.4,
        }
    }
}

/// Wraps an angle into (−π, π].
pub fn wrap(a: f64) -> f64 {
    let two_pi = 2.0 * std::f64::consts::PI;
    let r = a - two_pi * libm::floor((a + std::f64::consts::PI) / two_pi);
    if r <= -std::f64::consts::PI {
        r + two_pi
    } else {
        r
    }
}

/// Wheel speeds for forward speed `v` and angular speed `w`, scaled down together (so the
/// path's curvature is kept) when a wheel would exceed `limit`.
pub fn mix(v: f64, w: f64, gains: &DriveGains, limit: f64) -> Wheels {
    let half = w * gains.track / 2.0;
    let (l, r) = (v - half, v + half);
    let big = l.abs().max(r.abs());
    let (l, r) = if big > limit {
        (l * limit / big, r * limit / big)
    } else {
        (l, r)
    };
    // Rounding in the scaling must not step over the limit.
    (l.clamp(-limit, limit), r.clamp(-limit, limit))
}

/// Turns on the spot towards `heading`.
pub fn turn_to(pose: &Pose, heading: f64, gains: &DriveGains, limit: f64) -> Wheels {
    let e = wrap(heading - pose.heading);
    // Slow enough near the target to stop within the acceleration limit.
    let w_max = (2.0 * gains.decel * e.abs() * gains.track / 2.0).sqrt() / (gains.track / 2.0);
    let w = (gains.turn * e).clamp(-w_max, w_max);
    mix(0.0, w, gains, limit)
}

/// Drives to `target`: turns on the spot while the heading error is large, else drives with
/// steering, slowing to stop there.
pub fn go_to(pose: &Pose, target: Vector2<f64>, gains: &DriveGains, limit: f64) -> Wheels {
    let d = target - pose.position;
    let dist = d.norm();
    let e = wrap(libm::atan2(d.y, d.x) - pose.heading);
    if e.abs() > gains.turn_first {
        return turn_to(pose, libm::atan2(d.y, d.x), gains, limit);
    }
    let v = (gains.forward * dist)
        .min((2.0 * gains.decel * dist).sqrt())
        .min(limit)
        * libm::cos(e).max(0.0);
    mix(v, gains.turn * e, gains, limit)
}
