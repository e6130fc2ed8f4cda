//! A Pinball table's free space for the ball's centre: outside every obstacle and at least a
//! ball radius from every edge.

use skillbus_sim::PinballConfig;

/// Whether the ball can be centred at `(x, y)` without touching an obstacle.
pub fn free_space(config: &PinballConfig) -> impl Fn(f64, f64) -> bool + '_ {
    let r2 = config.ball_radius() * config.ball_radius();
    move |x, y| {
        config
            .polygons()
            .iter()
            .all(|poly| !inside(poly, x, y) && edges(poly).all(|(a, b)| dist2(a, b, x, y) > r2))
    }
}

/// The polygon's edges, closing it.
fn edges(poly: &[[f64; 2]]) -> impl Iterator<Item = ([f64; 2], [f64; 2])> + '_ {
    poly.iter()
        .zip(poly.iter().cycle().skip(1))
        .map(|(a, b)| (*a, *b))
}

/// Even-odd rule.
fn inside(poly: &[[f64; 2]], x: f64, y: f64) -> bool {
    let mut odd = false;
    for (a, b) in edges(poly) {
        if (a[1] > y) != (b[1] > y) {
            let cross = a[0] + (y - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
            if x < cross {
                odd = !odd;
            }
        }
    }
    odd
}

/// Squared distance from `(x, y)` to the segment `a`–`b`.
fn dist2(a: [f64; 2], b: [f64; 2], x: f64, y: f64) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let len2 = dx * dx + dy * dy;
    let t = if len2 > 0.0 {
        (((x - a[0]) * dx + (y - a[1]) * dy) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let (ox, oy) = (x - a[0] - t * dx, y - a[1] - t * dy);
    ox * ox + oy * oy
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn inside_outside_and_clearance() {
        let c = PinballConfig::parse(
            "ball 0.05\ntarget 0.9 0.9 0.05\nstart 0.1 0.1\npolygon 0.4 0.4 0.6 0.4 0.6 0.6 0.4 0.6\n",
            "t",
        )
        .unwrap();
        let free = free_space(&c);
        assert!(!free(0.5, 0.5), "inside");
        assert!(!free(0.64, 0.5), "closer than the radius");
        assert!(!free(0.63, 0.63), "near the corner");
        assert!(free(0.66, 0.5) && free(0.64, 0.64) && free(0.1, 0.1));
        let hard = PinballConfig::builtin("hard-two").unwrap();
        let free = free_space(&hard);
        for s in hard.starts() {
            assert!(free(s[0], s[1]));
        }
        // The walls' thickness (0.01) plus the radius.
        assert!(!free(0.02, 0.3) && free(0.03, 0.3));
    }
}
