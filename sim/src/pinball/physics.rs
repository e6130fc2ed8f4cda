//! The Pinball step (DESIGN.md §6), in phases: thrust, move, collide, goal, drag, bounds.
//!
//! One step is 20 substeps. The first adds the action's thrust (±0.2 on one axis) and clips
//! each velocity component. Each substep moves the ball by `v·r/20`, then tests every obstacle
//! whose bounding box, grown by `r`, contains the ball: an edge is hit when its closest point
//! `c` has `|p − c|² ≤ r²` and the ball moves towards it (angle between `c − p` and `v` at most
//! π/1.99). A polygon with one hit edge reflects `v` about that edge; with two or more it
//! reverses `v`. If exactly one polygon was hit, `v` becomes its result (and on the last
//! substep the ball moves once more); if several were, `v` is reversed. Reaching the goal
//! (`|p − target| < R`) ends the step at once. Otherwise `v *= 0.995` and the bounds are
//! enforced.
//!
//! The arithmetic follows the reference (RLPy's Pinball under NumPy) operation for operation,
//! including the sign of zeros, so trajectories match the goldens bit for bit; see
//! [`super::numerics`]. Shortcuts taken here (bounding-box culling, stopping once a result is
//! decided, the conservative distance pre-test) never change a result.

use std::f64::consts::PI;

use super::geometry::{Edge, TWO_PI, Table, angle_between, heading};
use super::numerics::{dot2, norm2};

/// Substeps per step.
pub const SUBSTEPS: usize = 20;
/// Velocity factor applied once per step.
pub const DRAG: f64 = 0.995;
/// Thrust added by an action, per axis.
pub const THRUST: f64 = 1.0 / 5.0;
/// Largest angle between `c − p` and `v` that still counts as moving towards an edge.
const TOWARDS: f64 = PI / 1.99;
/// Relative margin of the plain-arithmetic goal pre-test: far larger than its rounding error
/// (a few ulp), so the pre-test never decides differently from the exact test.
const MARGIN: f64 = 1.0 + 1e-6;

/// Which rule set: Konidaris's Java or RLPy's. They share the physics and differ in three
/// constants and choices.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Rules {
    /// Velocity clip ±1, leaving the unit square zeroes the velocity, random start.
    #[default]
    Java,
    /// Velocity clip ±2, leaving the unit square keeps the velocity, always the first start.
    Rlpy,
}

impl Rules {
    /// The thrust clip: each velocity component is clipped to `±clip()` after thrust.
    pub fn clip(self) -> f64 {
        match self {
            Rules::Java => 1.0,
            Rules::Rlpy => 2.0,
        }
    }

    /// Whether putting the ball back into the unit square also stops it.
    pub fn bounds_zero_velocity(self) -> bool {
        matches!(self, Rules::Java)
    }

    /// Whether a reset picks a random start point (otherwise the first).
    pub fn random_start(self) -> bool {
        matches!(self, Rules::Java)
    }
}

/// The five actions, in index order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Thrust {
    /// Action 0: `+x`.
    PlusX,
    /// Action 1: `+y`.
    PlusY,
    /// Action 2: `−x`.
    MinusX,
    /// Action 3: `−y`.
    MinusY,
    /// Action 4: no thrust.
    None,
}

impl Thrust {
    /// All actions, by index.
    pub const ALL: [Thrust; 5] = [
        Thrust::PlusX,
        Thrust::PlusY,
        Thrust::MinusX,
        Thrust::MinusY,
        Thrust::None,
    ];
    /// Action names, by index.
    pub const NAMES: [&'static str; 5] = ["+x", "+y", "-x", "-y", "none"];

    /// The action with this index, if any.
    pub fn from_index(index: u32) -> Option<Thrust> {
        Self::ALL.get(index as usize).copied()
    }

    /// Velocity change `(Δẋ, Δẏ)`, as the reference computes it (`±1/5.0`, or `0/5.0`).
    fn delta(self) -> (f64, f64) {
        match self {
            Thrust::PlusX => (THRUST, 0.0),
            Thrust::PlusY => (0.0, THRUST),
            Thrust::MinusX => (-THRUST, 0.0),
            Thrust::MinusY => (0.0, -THRUST),
            Thrust::None => (0.0, 0.0),
        }
    }

    /// Step reward: −1 for no thrust, −5 for a thrust.
    pub fn cost(self) -> f64 {
        if self == Thrust::None { -1.0 } else { -5.0 }
    }
}

/// The ball: position and velocity, the observation `[x, y, ẋ, ẏ]`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Ball {
    /// Position, x.
    pub x: f64,
    /// Position, y.
    pub y: f64,
    /// Velocity, x.
    pub xdot: f64,
    /// Velocity, y.
    pub ydot: f64,
}

impl Ball {
    /// `[x, y, ẋ, ẏ]`.
    pub fn to_array(self) -> [f64; 4] {
        [self.x, self.y, self.xdot, self.ydot]
    }

    /// From `[x, y, ẋ, ẏ]`.
    pub fn from_array(s: [f64; 4]) -> Ball {
        Ball {
            x: s[0],
            y: s[1],
            xdot: s[2],
            ydot: s[3],
        }
    }
}

/// What the collision phase found in one substep.
enum Contact {
    None,
    /// Exactly one polygon was hit; the new velocity it gives.
    One(f64, f64),
    /// Two or more polygons were hit.
    Several,
}

/// Advances the ball one step; returns whether it reached the goal.
pub fn step(table: &Table, rules: Rules, ball: &mut Ball, action: Thrust) -> bool {
    for substep in 0..SUBSTEPS {
        if substep == 0 {
            thrust(ball, action, rules.clip());
        }
        advance(table, ball);
        match collide(table, ball) {
            Contact::None => {}
            Contact::One(xdot, ydot) => {
                // The reference accumulates effects onto an integer zero vector, which turns a
                // -0.0 component into +0.0; `0.0 + v` does the same.
                ball.xdot = 0.0 + xdot;
                ball.ydot = 0.0 + ydot;
                if substep == SUBSTEPS - 1 {
                    advance(table, ball);
                }
            }
            Contact::Several => {
                ball.xdot = -ball.xdot;
                ball.ydot = -ball.ydot;
            }
        }
        if in_goal(table, ball) {
            // RLPy's environment checks the bounds after every step, the goal step included;
            // the goal step gets no drag.
            bounds(ball, rules);
            return true;
        }
    }
    drag(ball);
    bounds(ball, rules);
    false
}

/// Phase 1: thrust, then clip each component to `±clip`.
#[inline]
fn thrust(ball: &mut Ball, action: Thrust, clip: f64) {
    let (dx, dy) = action.delta();
    ball.xdot = clip_to(ball.xdot + dx, clip);
    ball.ydot = clip_to(ball.ydot + dy, clip);
}

#[inline]
fn clip_to(mut v: f64, clip: f64) -> f64 {
    if v > clip {
        v = clip;
    }
    if v < -clip {
        v = -clip;
    }
    v
}

/// Phase 2: move by `v·r/20`.
#[inline]
fn advance(table: &Table, ball: &mut Ball) {
    ball.x += ball.xdot * table.radius / 20.0;
    ball.y += ball.ydot * table.radius / 20.0;
}

/// Phase 3: test the obstacles near the ball (the grid's candidates for its cell).
fn collide(table: &Table, ball: &Ball) -> Contact {
    let r = table.radius;
    let (left, right, below, above) = (ball.x - r, ball.x + r, ball.y - r, ball.y + r);
    // Heading of the velocity, shared by every edge test of this substep (computed on demand).
    let mut v_heading = None;
    let mut hits = 0;
    let mut result = Contact::None;
    for (index, edge_ids) in table.grid.near(ball.x, ball.y) {
        let obstacle = &table.obstacles[index];
        // The reference's bounding-box test, kept for exactness at the margins.
        if left > obstacle.max_x
            || right < obstacle.min_x
            || below > obstacle.max_y
            || above < obstacle.min_y
        {
            continue;
        }
        let mut hit: Option<&Edge> = None;
        let mut corner = false;
        for &e in edge_ids {
            let edge = &table.edges[e as usize];
            if edge_hit(table, ball, edge, &mut v_heading) {
                if hit.is_some() {
                    corner = true;
                    break;
                }
                hit = Some(edge);
            }
        }
        let Some(edge) = hit else { continue };
        hits += 1;
        if hits > 1 {
            return Contact::Several;
        }
        result = if corner {
            Contact::One(-ball.xdot, -ball.ydot)
        } else {
            let vh = *v_heading.get_or_insert_with(|| heading(ball.xdot, ball.ydot));
            let (xdot, ydot) = reflect(ball, edge, vh);
            Contact::One(xdot, ydot)
        };
    }
    result
}

/// Whether the ball touches `edge` and moves towards it.
#[inline]
fn edge_hit(table: &Table, ball: &Ball, edge: &Edge, v_heading: &mut Option<f64>) -> bool {
    let dx = ball.x - edge.p0[0];
    let dy = ball.y - edge.p0[1];
    // Pre-test in plain arithmetic: far from the edge, the exact test cannot pass either.
    {
        let t = clamp01((dx * edge.dir[0] + dy * edge.dir[1]) * edge.inv_len2);
        let ox = ball.x - (edge.p0[0] + edge.dir[0] * t);
        let oy = ball.y - (edge.p0[1] + edge.dir[1] * t);
        if ox * ox + oy * oy > table.hit_pretest {
            return false;
        }
    }
    let t = clamp01(dot2(dx, dy, edge.dir[0], edge.dir[1]) / edge.len2);
    let cx = edge.p0[0] + edge.dir[0] * t;
    let cy = edge.p0[1] + edge.dir[1] * t;
    let ox = ball.x - cx;
    let oy = ball.y - cy;
    // As the reference's `if distance <= r²` (a NaN distance is no hit).
    let touching = dot2(ox, oy, ox, oy) <= table.radius2;
    if !touching {
        return false;
    }
    let vh = *v_heading.get_or_insert_with(|| heading(ball.xdot, ball.ydot));
    let mut angle = angle_between(heading(cx - ball.x, cy - ball.y), vh);
    if angle > PI {
        angle = TWO_PI - angle;
    }
    // The reference rejects `angle > π/1.99` and accepts everything else.
    let moving_away = angle > TOWARDS;
    !moving_away
}

/// `t` clamped to [0, 1] as the reference does (NaN and −0.0 pass through unchanged).
#[inline]
fn clamp01(t: f64) -> f64 {
    t.clamp(0.0, 1.0)
}

/// The velocity reflected about `edge`, by the reference's angle arithmetic.
fn reflect(ball: &Ball, edge: &Edge, v_heading: f64) -> (f64, f64) {
    let mut theta = angle_between(v_heading, edge.heading) - PI;
    if theta < 0.0 {
        theta += TWO_PI;
    }
    theta += edge.rotation;
    if theta > TWO_PI {
        theta -= TWO_PI;
    }
    let speed = norm2(ball.xdot, ball.ydot);
    (speed * theta.cos(), speed * theta.sin())
}

/// Phase 4: the goal test, `|p − target| < R`.
#[inline]
fn in_goal(table: &Table, ball: &Ball) -> bool {
    let dx = ball.x - table.target[0];
    let dy = ball.y - table.target[1];
    let r = table.target_radius;
    if dx * dx + dy * dy > r * r * MARGIN {
        return false;
    }
    norm2(dx, dy) < r
}

/// Phase 5: drag.
#[inline]
fn drag(ball: &mut Ball) {
    ball.xdot *= DRAG;
    ball.ydot *= DRAG;
}

/// Phase 6: back into the unit square (x > 1 → 0.95, x < 0 → 0.05, same for y).
#[inline]
fn bounds(ball: &mut Ball, rules: Rules) {
    let mut out = false;
    if ball.x > 1.0 {
        ball.x = 0.95;
        out = true;
    }
    if ball.x < 0.0 {
        ball.x = 0.05;
        out = true;
    }
    if ball.y > 1.0 {
        ball.y = 0.95;
        out = true;
    }
    if ball.y < 0.0 {
        ball.y = 0.05;
        out = true;
    }
    if out && rules.bounds_zero_velocity() {
        ball.xdot = 0.0;
        ball.ydot = 0.0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pinball::PinballConfig;

    fn table(name: &str) -> Table {
        Table::new(&PinballConfig::builtin(name).unwrap())
    }

    #[test]
    fn free_flight_and_drag() {
        let t = table("empty");
        let mut b = Ball {
            x: 0.5,
            y: 0.5,
            xdot: 0.0,
            ydot: 0.0,
        };
        assert!(!step(&t, Rules::Java, &mut b, Thrust::PlusX));
        assert_eq!(b.xdot, 0.2 * 0.995);
        assert_eq!(b.ydot, 0.0);
        assert!((b.x - (0.5 + 0.2 * 0.02)).abs() < 1e-15);
    }

    #[test]
    fn clip_per_rule_set() {
        let t = table("empty");
        for (rules, clip) in [(Rules::Java, 1.0), (Rules::Rlpy, 2.0)] {
            let mut b = Ball {
                x: 0.5,
                y: 0.5,
                xdot: clip - 0.05,
                ydot: -clip + 0.05,
            };
            step(&t, rules, &mut b, Thrust::PlusX);
            assert_eq!(b.xdot, clip * DRAG);
            step(&t, rules, &mut b, Thrust::MinusY);
            assert_eq!(b.ydot, -clip * DRAG);
        }
    }

    #[test]
    fn bounds_per_rule_set() {
        // No obstacles at all: the ball can leave the square.
        let c =
            PinballConfig::parse("ball 0.02\ntarget 0.5 0.5 0.01\nstart 0.9 0.9\n", "t").unwrap();
        let t = Table::new(&c);
        for rules in [Rules::Java, Rules::Rlpy] {
            let mut b = Ball {
                x: 0.999,
                y: 0.0005,
                xdot: 1.0,
                ydot: -1.0,
            };
            step(&t, rules, &mut b, Thrust::None);
            assert_eq!((b.x, b.y), (0.95, 0.05));
            if rules == Rules::Java {
                assert_eq!((b.xdot, b.ydot), (0.0, 0.0));
            } else {
                assert_eq!((b.xdot, b.ydot), (DRAG, -DRAG));
            }
            let mut b = Ball {
                x: 0.0005,
                y: 0.9999,
                xdot: -1.0,
                ydot: 1.0,
            };
            step(&t, rules, &mut b, Thrust::None);
            assert_eq!((b.x, b.y), (0.05, 0.95));
            assert_eq!(b.xdot == 0.0, rules == Rules::Java);
        }
    }

    #[test]
    fn wall_reflects_and_preserves_speed() {
        let t = table("empty");
        // Heading down into the bottom wall (top at y = 0.01).
        let mut b = Ball {
            x: 0.5,
            y: 0.035,
            xdot: 0.3,
            ydot: -0.8,
        };
        step(&t, Rules::Rlpy, &mut b, Thrust::None);
        assert!(b.ydot > 0.0, "{b:?}");
        assert!((b.xdot - 0.3 * DRAG).abs() < 1e-12);
        assert!((b.ydot - 0.8 * DRAG).abs() < 1e-12);
    }

    #[test]
    fn corner_reverses() {
        // The box's central square has corners at (0.45, 0.45); come in diagonally.
        let t = table("box");
        let mut b = Ball {
            x: 0.43,
            y: 0.43,
            xdot: 0.5,
            ydot: 0.5,
        };
        step(&t, Rules::Rlpy, &mut b, Thrust::None);
        assert!(b.xdot < 0.0 && b.ydot < 0.0, "{b:?}");
    }

    #[test]
    fn goal_ends_the_step() {
        let t = table("simple");
        let mut b = Ball {
            x: 0.9,
            y: 0.25,
            xdot: 0.0,
            ydot: -1.0,
        };
        assert!(step(&t, Rules::Java, &mut b, Thrust::None));
        // No drag on the goal step.
        assert_eq!(b.ydot, -1.0);
        assert!(norm2(b.x - 0.9, b.y - 0.2) < 0.04);
    }

    static TABLES: std::sync::LazyLock<[Table; 2]> =
        std::sync::LazyLock::new(|| [table("hard"), table("medium")]);

    proptest::proptest! {
        /// DESIGN rule 3: from any finite state near the table, any actions give finite states.
        #[test]
        fn steps_stay_finite(
            x in -0.1..1.1_f64, y in -0.1..1.1_f64, xdot in -3.0..3.0_f64, ydot in -3.0..3.0_f64,
            actions in proptest::collection::vec(0..5_u32, 1..60),
            rlpy in proptest::bool::ANY,
        ) {
            let rules = if rlpy { Rules::Rlpy } else { Rules::Java };
            for t in TABLES.iter() {
                let mut b = Ball { x, y, xdot, ydot };
                for &a in &actions {
                    step(t, rules, &mut b, Thrust::from_index(a).unwrap());
                    proptest::prop_assert!(b.to_array().iter().all(|v| v.is_finite()), "{b:?}");
                    proptest::prop_assert!((0.0..=1.0).contains(&b.x) && (0.0..=1.0).contains(&b.y), "{b:?}");
                }
            }
        }
    }

    #[test]
    fn actions_and_costs() {
        assert_eq!(Thrust::from_index(4), Some(Thrust::None));
        assert_eq!(Thrust::from_index(5), None);
        assert_eq!(Thrust::None.cost(), -1.0);
        assert_eq!(Thrust::MinusY.cost(), -5.0);
        assert_eq!(THRUST, 0.2);
    }
}
