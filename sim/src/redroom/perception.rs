//! Perception: which features the camera sees (in its field of view and reached by a ray
//! cast through rapier's query pipeline), and each feature's torso and endpoint variables,
//! with sensor noise; out of sight, the last sighting is held.

use nalgebra::Vector2;
use rand::Rng;

use super::layout::FeatureGeom;
use super::world::World;

/// How far past a door's entrance (on the wall's near face) the camera must see for the
/// entrance to count as visible, m: through the wall and 5 cm beyond, so a shut leaf hides it.
pub const SEE_THROUGH: f64 = 0.15;

/// Standard deviations of the sensor noise added to each sighting.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorNoise {
    /// On distances and endpoint differences, m.
    pub distance: f64,
    /// On angles, radians.
    pub angle: f64,
}

/// The six variables of a sighting: distance, wall distance, angle, endpoint n, t, z.
pub type Sighting = [f64; 6];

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

/// The true (noise-free) variables of `f` from the world as it is.
pub fn exact(world: &World, f: &FeatureGeom) -> Sighting {
    let pose = world.pose();
    let to = f.position - pose.position;
    let into_wall = -f.normal;
    let angle = wrap(pose.heading - libm::atan2(into_wall.y, into_wall.x));
    let e = world.endpoint_in_room();
    let d = Vector2::new(e.x, e.y) - f.position;
    let tangent = Vector2::new(-f.normal.y, f.normal.x);
    [
        to.norm(),
        -to.dot(&f.normal),
        angle,
        d.dot(&f.normal),
        d.dot(&tangent),
        e.z - f.height,
    ]
}

/// Whether the camera sees `f` now: within half the field of view of the heading, and a ray
/// from the torso reaches it (for an entrance: reaches [`SEE_THROUGH`] past it).
pub fn visible(world: &World, f: &FeatureGeom) -> bool {
    let pose = world.pose();
    let target = match f.door {
        Some(_) => f.position - f.normal * SEE_THROUGH,
        None => f.position,
    };
    let to = target - pose.position;
    let dist = to.norm();
    if dist < 1e-9 {
        return true;
    }
    let bearing = wrap(libm::atan2(to.y, to.x) - pose.heading);
    if bearing.abs() > world.model().half_fov {
        return false;
    }
    // Stop just short of the feature's own wall.
    world.cast(pose.position, to / dist, dist - 0.02).is_none()
}

/// Updates `held` (one sighting per feature) from what is visible now, with noise drawn from
/// `rng` for each visible feature, and returns the visible flags.
pub fn observe<R: Rng + ?Sized>(
    world: &World,
    features: &[FeatureGeom],
    held: &mut [Sighting],
    noise: SensorNoise,
    rng: &mut R,
) -> Vec<bool> {
    features
        .iter()
        .zip(held.iter_mut())
        .map(|(f, h)| {
            let seen = visible(world, f);
            if seen {
                let mut s = exact(world, f);
                for (i, v) in s.iter_mut().enumerate() {
                    let sd = if i == 2 { noise.angle } else { noise.distance };
                    *v += sd * gaussian(rng);
                }
                s[2] = wrap(s[2]);
                *h = s;
            }
            seen
        })
        .collect()
}

/// A standard normal draw (Box–Muller; one of the pair).
pub fn gaussian<R: Rng + ?Sized>(rng: &mut R) -> f64 {
    let u1: f64 = rng.random::<f64>().max(f64::MIN_POSITIVE);
    let u2: f64 = rng.random();
    libm::sqrt(-2.0 * libm::log(u1)) * libm::cos(2.0 * std::f64::consts::PI * u2)
}
