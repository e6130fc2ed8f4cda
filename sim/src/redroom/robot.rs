//! The robot's body: a differential-drive base with wheel-speed and acceleration limits, and
//! one arm endpoint positioned in the torso's frame within reach limits.

use nalgebra::Vector3;

/// Dimensions and limits of the robot (a uBot-5-sized base: seed §6.1.1).
///
/// The endpoint is in the torso's frame: `x` forward, `y` to the left, `z` up from the floor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotModel {
    /// Radius of the base's footprint, m.
    pub radius: f64,
    /// Distance between the wheels, m.
    pub track: f64,
    /// Largest wheel ground speed, m/s (either direction).
    pub wheel_speed: f64,
    /// Largest change of a wheel's speed, m/s².
    pub wheel_accel: f64,
    /// Largest endpoint speed per axis, m/s.
    pub endpoint_speed: f64,
    /// Reach limits of the endpoint: forward, left, up (min, max).
    pub reach_min: Vector3<f64>,
    pub reach_max: Vector3<f64>,
    /// Where the endpoint rests when withdrawn (and at every reset).
    pub withdrawn: Vector3<f64>,
    /// Radius of the endpoint's ball, m.
    pub endpoint_radius: f64,
    /// Half the camera's field of view, radians.
    pub half_fov: f64,
}

impl Default for RobotModel {
    fn default() -> RobotModel {
        RobotModel {
            radius: 0.25,
            track: 0.4,
            wheel_speed: 0.2,
            wheel_accel: 0.6,
            endpoint_speed: 0.1,
            reach_min: Vector3::new(0.15, -0.35, 0.2),
            reach_max: Vector3::new(0.75, 0.35, 1.4),
            withdrawn: Vector3::new(0.15, 0.0, 0.6),
            endpoint_radius: 0.02,
            half_fov: 0.6,
        }
    }
}

impl RobotModel {
    /// Forward and angular speed of the base for the given wheel speeds.
    pub fn twist(&self, left: f64, right: f64) -> (f64, f64) {
        ((left + right) / 2.0, (right - left) / self.track)
    }

    /// The endpoint clamped into its reach limits.
    pub fn clamp_reach(&self, e: Vector3<f64>) -> Vector3<f64> {
        e.zip_zip_map(&self.reach_min, &self.reach_max, |v, lo, hi| {
            v.clamp(lo, hi)
        })
    }
}
