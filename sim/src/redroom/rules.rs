//! The objects' rules: which touches actuate an object, and what an actuation does to the
//! room's bits and doors. Pure functions of the room, the bits and the touch.

use nalgebra::Vector3;

use super::room::{Motion, Object, ObjectKind, Room};

/// Slowest endpoint motion (m/s) in the actuating direction that counts as a push or a pull.
pub const ACTUATION_SPEED: f64 = 0.02;
/// Half the height of a push object's contact region, m.
pub const PUSH_HALF_HEIGHT: f64 = 0.08;
/// How far below a pull object's centroid its contact region reaches, m (a handle is pulled
/// down through it).
pub const PULL_DEPTH: f64 = 0.25;

/// How far an object's contact region reaches out from its wall, m: 12 cm for push objects,
/// 20 cm for pull objects, so an endpoint held 15 cm out touches a handle but not a button.
pub fn contact_depth(kind: ObjectKind) -> f64 {
    match kind.motion() {
        Motion::Push => 0.12,
        Motion::PullDown => 0.2,
    }
}

/// Whether the endpoint at height `z`, touching `object` in the plane, lies inside its contact
/// region in height too.
pub fn in_height(object: &Object, z: f64) -> bool {
    let h = object.height;
    match object.kind.motion() {
        Motion::Push => (z - h).abs() <= PUSH_HALF_HEIGHT,
        Motion::PullDown => z <= h + PUSH_HALF_HEIGHT && z >= h - PULL_DEPTH,
    }
}

/// Whether an endpoint displacement of `delta` over `dt` seconds is the object's actuating
/// motion: into the wall for push objects, downwards for pull objects.
pub fn actuating(object: &Object, delta: Vector3<f64>, dt: f64) -> bool {
    let speed = match object.kind.motion() {
        Motion::Push => -(delta.x * object.normal.x + delta.y * object.normal.y) / dt,
        Motion::PullDown => -delta.z / dt,
    };
    speed >= ACTUATION_SPEED
}

/// What one actuation did.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Outcome {
    /// Its conditions did not hold, or a set-once bit was already set: nothing changed.
    Ignored,
    /// The object's bit changed (to the value given); doors may have moved too.
    Changed(bool),
}

/// Applies one actuation of object `o` to `bits` (one per object, then one per door).
///
/// The rule holds when every `requires` bit is set and every `forbids` bit is clear. Then a
/// toggling object flips its bit and a set-once object sets it (once); if the object's bit is
/// set afterwards its `opens` doors open and its `closes` doors close.
pub fn actuate(room: &Room, bits: &mut [bool], o: usize) -> Outcome {
    let rule = &room.objects[o].rule;
    let holds = rule.requires.iter().all(|&b| bits[b]) && rule.forbids.iter().all(|&b| !bits[b]);
    if !holds || (!rule.toggles && bits[o]) {
        return Outcome::Ignored;
    }
    bits[o] = !bits[o];
    if bits[o] {
        for &d in &rule.opens {
            bits[room.door_bit(d)] = true;
        }
        for &d in &rule.closes {
            bits[room.door_bit(d)] = false;
        }
    }
    Outcome::Changed(bits[o])
}

/// The episode is over: a goal object's bit is set.
pub fn solved(room: &Room, bits: &[bool]) -> bool {
    room.objects
        .iter()
        .enumerate()
        .any(|(i, o)| o.rule.goal && bits[i])
}
