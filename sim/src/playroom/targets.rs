//! What "over" means, and the 15 option targets of seed §4.2.1 (each effector over each of the
//! five featured objects) with a step-optimal policy for reaching each.
//!
//! **Definition.** An effector (a point) is *over* an object (a disc of radius
//! [`OBJECT_RADIUS`]) when the Euclidean distance from the effector to the object's centre is
//! strictly less than [`OBJECT_RADIUS`]. Object discs never overlap (their centres are at least
//! `2r` apart, see [`super::layout`]), so an effector is over at most one object. Effectors move
//! on a lattice of pitch [`STEP`] = 0.05 and every disc has radius 0.05, so from anywhere in the
//! room some lattice point lies inside every disc (the farthest a disc centre can be from the
//! lattice is 0.025·√2 ≈ 0.035): every target is reachable.

use super::rules::{Direction, PlayAction, STEP};
use super::state::{Effector, Object, Room};

/// Radius of every object's disc.
pub const OBJECT_RADIUS: f64 = 0.05;

/// Whether effector `e` is over object `o` in `room` (strict distance test, module docs).
pub fn is_over(room: &Room, e: Effector, o: Object) -> bool {
    let ([ex, ey], [ox, oy]) = (room.effector(e), room.object(o));
    (ex - ox).hypot(ey - oy) < OBJECT_RADIUS
}

/// Whether effector `e` is over object `o` in a raw state vector; `false` for a vector of the
/// wrong length.
pub fn over(state: &[f64], e: Effector, o: Object) -> bool {
    Room::from_state(state).is_some_and(|r| is_over(&r, e, o))
}

/// The object effector `e` is over, if any.
pub fn object_under(room: &Room, e: Effector) -> Option<Object> {
    Object::ALL.into_iter().find(|&o| is_over(room, e, o))
}

/// An option target (seed §4.2.1): move `effector` over `object`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct OptionTarget {
    pub effector: Effector,
    pub object: Object,
}

impl OptionTarget {
    /// The 15 targets, effector-major (eye over each object, then marker, then hand), the same
    /// order as the pair abstractions of [`super::features::abstraction_library`].
    pub fn all() -> Vec<OptionTarget> {
        Effector::ALL
            .into_iter()
            .flat_map(|effector| {
                Object::FEATURED
                    .into_iter()
                    .map(move |object| OptionTarget { effector, object })
            })
            .collect()
    }

    /// `eye-red_button`, …: also the name of the matching pair abstraction.
    pub fn name(&self) -> String {
        format!("{}-{}", self.effector.name(), self.object.name())
    }

    /// Whether the target is reached in a raw state vector (see [`over`]).
    pub fn reached(&self, state: &[f64]) -> bool {
        over(state, self.effector, self.object)
    }

    /// The first move of a shortest path that puts the effector over the object; `None` when it
    /// is already over it. Index of the action: [`PlayAction::index`].
    pub fn toward(&self, room: &Room) -> Option<PlayAction> {
        toward(room, self.effector, self.object)
    }
}

/// The first move of a shortest path (fewest moves) that puts `e` over `o`; `None` when it
/// already is.
///
/// Among the lattice points `p + STEP·(i, j)` inside the disc, the one with the fewest moves
/// `|i| + |j|` is the goal (ties: the one nearest the centre, then the smallest `(i, j)`);
/// the move is along the axis with more moves left (ties: x). The straight path there stays in
/// the room, so no move is clamped. Replanning from the new position each step keeps the policy
/// a function of the state.
pub fn toward(room: &Room, e: Effector, o: Object) -> Option<PlayAction> {
    if is_over(room, e, o) {
        return None;
    }
    let ([px, py], [cx, cy]) = (room.effector(e), room.object(o));
    let (gx, gy) = ((cx - px) / STEP, (cy - py) / STEP);
    if !(gx.is_finite() && gy.is_finite()) {
        return None;
    }
    let span = (OBJECT_RADIUS / STEP).ceil() as i64 + 1;
    let (ix, iy) = (gx.round() as i64, gy.round() as i64);
    // (moves, distance to the centre, i, j) of the best lattice point so far.
    let mut best: Option<(i64, f64, i64, i64)> = None;
    for i in ix - span..=ix + span {
        for j in iy - span..=iy + span {
            let (x, y) = (px + STEP * i as f64, py + STEP * j as f64);
            let d = (x - cx).hypot(y - cy);
            if d >= OBJECT_RADIUS {
                continue;
            }
            let key = (i.abs() + j.abs(), d, i, j);
            if best.is_none_or(|k| key < k) {
                best = Some(key);
            }
        }
    }
    let (_, _, i, j) = best?;
    let dir = if i.abs() >= j.abs() && i != 0 {
        if i > 0 {
            Direction::PlusX
        } else {
            Direction::MinusX
        }
    } else if j > 0 {
        Direction::PlusY
    } else {
        Direction::MinusY
    };
    Some(PlayAction::Move(e, dir))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::playroom::layout::fallback_objects;
    use crate::playroom::rules::apply;

    fn room(eye: [f64; 2]) -> Room {
        Room {
            effectors: [eye, [0.0, 0.0], [1.0, 1.0]],
            objects: fallback_objects(),
            light: false,
            music: false,
        }
    }

    #[test]
    fn over_is_a_strict_distance_test() {
        // Red button at (0.2, 0.3), radius 0.05 (exact boundaries are left to rounding).
        assert!(is_over(&room([0.2, 0.3]), Effector::Eye, Object::RedButton));
        assert!(is_over(
            &room([0.23, 0.33]),
            Effector::Eye,
            Object::RedButton
        ));
        assert!(!is_over(
            &room([0.2501, 0.3]),
            Effector::Eye,
            Object::RedButton
        ));
        assert!(!is_over(
            &room([0.24, 0.34]),
            Effector::Eye,
            Object::RedButton
        ));
        assert_eq!(
            object_under(&room([0.5, 0.71]), Effector::Eye),
            Some(Object::Ball)
        );
        assert_eq!(object_under(&room([0.35, 0.5]), Effector::Eye), None);
        let s = room([0.8, 0.28]).to_state();
        assert!(over(&s, Effector::Eye, Object::LightSwitch));
        assert!(!over(&s[..19], Effector::Eye, Object::LightSwitch));
    }

    #[test]
    fn fifteen_targets_effector_major() {
        let all = OptionTarget::all();
        assert_eq!(all.len(), 15);
        assert_eq!(all[0].name(), "eye-red_button");
        assert_eq!(all[14].name(), "hand-ball");
        assert!(all.iter().all(|t| t.object != Object::Monkey));
    }

    #[test]
    fn toward_takes_the_fewest_moves() {
        // From (0.52, 0.51) to the red button at (0.2, 0.3): gaps of 6.4 and 4.2 steps. The
        // lattice points inside the disc nearest in moves are (−6, −4) (10 moves, 0.022 from
        // the centre), then (−7, −4) and (−6, −5) (11 moves).
        let target = OptionTarget {
            effector: Effector::Eye,
            object: Object::RedButton,
        };
        let mut r = room([0.52, 0.51]);
        let mut moves = 0;
        while let Some(a) = target.toward(&r) {
            apply(&mut r, a);
            moves += 1;
            assert!(moves < 50);
        }
        assert_eq!(moves, 10);
        let [x, y] = r.effector(Effector::Eye);
        assert!((x - 0.22).abs() < 1e-12 && (y - 0.31).abs() < 1e-12);
        assert!(target.reached(&r.to_state()));
        // Already over: no move.
        assert_eq!(target.toward(&room([0.2, 0.3])), None);
    }
}
