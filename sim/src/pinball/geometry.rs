//! The table compiled for the physics: obstacles with bounding boxes and per-edge constants.
//!
//! Everything precomputed here is computed with the same operations, in the same order, as the
//! reference computes it inside the step, so using it changes no bit of the result.

use std::f64::consts::PI;

use super::config::PinballConfig;
use super::numerics::{atan2, dot2};

/// 2π, as `2 * np.pi`.
pub(crate) const TWO_PI: f64 = 2.0 * PI;

/// The reference's angle between two vectors: `atan2(v1.x, v1.y) − atan2(v2.x, v2.y)`, lifted
/// into `[0, 2π)` by one `+2π` when negative. (Note the swapped `atan2` arguments: the angle is
/// measured from the y axis, which the reflection formula relies on.)
#[inline]
pub(crate) fn angle_between(atan_v1: f64, atan_v2: f64) -> f64 {
    let diff = atan_v1 - atan_v2;
    if diff < 0.0 { diff + TWO_PI } else { diff }
}

/// The reference's `atan2(v.x, v.y)` of a vector.
#[inline]
pub(crate) fn heading(x: f64, y: f64) -> f64 {
    atan2(x, y)
}

/// One polygon edge from `p0` to `p1`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Edge {
    pub p0: [f64; 2],
    /// `p1 − p0`.
    pub dir: [f64; 2],
    /// `dir · dir` (NumPy's rounding).
    pub len2: f64,
    /// `1 / len2`, for the plain-arithmetic pre-test only.
    pub inv_len2: f64,
    /// Heading of the edge oriented left to right (`p1 − p0`, or `p0 − p1` when that has a
    /// negative x), used by the reflection.
    pub heading: f64,
    /// `angle_between(heading([-1, 0]), heading)`, the edge's rotation term of the reflection.
    pub rotation: f64,
}

impl Edge {
    fn new(p0: [f64; 2], p1: [f64; 2]) -> Self {
        let dir = [p1[0] - p0[0], p1[1] - p0[1]];
        let len2 = dot2(dir[0], dir[1], dir[0], dir[1]);
        // Computed as the reference does (both differences direct, not negated: the sign of a
        // zero component matters to atan2).
        let oriented = if dir[0] < 0.0 {
            [p0[0] - p1[0], p0[1] - p1[1]]
        } else {
            dir
        };
        let heading = heading(oriented[0], oriented[1]);
        let rotation = angle_between(atan2(-1.0, 0.0), heading);
        Edge {
            p0,
            dir,
            len2,
            inv_len2: 1.0 / len2,
            heading,
            rotation,
        }
    }
}

/// One polygon: its axis-aligned bounding box and the range of its edges in [`Table::edges`].
#[derive(Debug, Clone, Copy)]
pub(crate) struct Obstacle {
    pub min_x: f64,
    pub max_x: f64,
    pub min_y: f64,
    pub max_y: f64,
    pub edges: (usize, usize),
}

/// Cells per side of the broad-phase grid.
const GRID: usize = 64;

/// Broad phase: a uniform grid over the unit square listing, per cell, the obstacles and the
/// edges of each that a ball centred in the cell could touch.
///
/// It is conservative: an edge is listed in every cell within the ball radius (plus a margin
/// far above any rounding error) of it, cells are widened by 1e-9 against rounding of the cell
/// index, and the outer cells reach far outside the square. So every edge that the exact test
/// could accept is tested, and the result is the reference's: this only removes work.
#[derive(Debug, Clone)]
pub(crate) struct Grid {
    /// Per cell (row-major, `iy * GRID + ix`): range into `entries`.
    cells: Vec<(u32, u32)>,
    /// (obstacle, range into `edge_ids`).
    entries: Vec<(u32, u32, u32)>,
    edge_ids: Vec<u32>,
}

impl Grid {
    fn new(obstacles: &[Obstacle], edges: &[Edge], radius: f64) -> Self {
        let grow = radius * (1.0 + 1e-6) + 1e-12;
        // Outer cells reach far beyond any reachable position (finite, to keep the arithmetic
        // free of infinities).
        let bound = |i: usize| -> (f64, f64) {
            let lo = if i == 0 {
                -1e6
            } else {
                i as f64 / GRID as f64 - 1e-9
            };
            let hi = if i == GRID - 1 {
                1e6
            } else {
                (i + 1) as f64 / GRID as f64 + 1e-9
            };
            (lo, hi)
        };
        let mut grid = Grid {
            cells: Vec::with_capacity(GRID * GRID),
            entries: Vec::new(),
            edge_ids: Vec::new(),
        };
        for iy in 0..GRID {
            let (y_lo, y_hi) = bound(iy);
            for ix in 0..GRID {
                let (x_lo, x_hi) = bound(ix);
                let rect = Rect {
                    x_lo,
                    x_hi,
                    y_lo,
                    y_hi,
                };
                let first_entry = grid.entries.len() as u32;
                for (o, obstacle) in obstacles.iter().enumerate() {
                    let first_edge = grid.edge_ids.len() as u32;
                    let (start, end) = obstacle.edges;
                    for (e, edge) in edges.iter().enumerate().take(end).skip(start) {
                        let b = [edge.p0[0] + edge.dir[0], edge.p0[1] + edge.dir[1]];
                        let boxes_meet = edge.p0[0].min(b[0]) - grow <= x_hi
                            && edge.p0[0].max(b[0]) + grow >= x_lo
                            && edge.p0[1].min(b[1]) - grow <= y_hi
                            && edge.p0[1].max(b[1]) + grow >= y_lo;
                        if boxes_meet && rect.distance_to_segment(edge.p0, b) <= grow {
                            grid.edge_ids.push(e as u32);
                        }
                    }
                    if grid.edge_ids.len() as u32 > first_edge {
                        grid.entries
                            .push((o as u32, first_edge, grid.edge_ids.len() as u32));
                    }
                }
                grid.cells.push((first_entry, grid.entries.len() as u32));
            }
        }
        grid
    }

    /// The cell's entries: (obstacle, edge ids) for a ball centred at `(x, y)`.
    #[inline]
    pub(crate) fn near(&self, x: f64, y: f64) -> impl Iterator<Item = (usize, &[u32])> {
        // `as` saturates (NaN → 0), and the outer cells reach to infinity.
        let ix = ((x * GRID as f64) as i64).clamp(0, GRID as i64 - 1) as usize;
        let iy = ((y * GRID as f64) as i64).clamp(0, GRID as i64 - 1) as usize;
        let (a, b) = self.cells[iy * GRID + ix];
        self.entries[a as usize..b as usize]
            .iter()
            .map(move |&(o, s, e)| (o as usize, &self.edge_ids[s as usize..e as usize]))
    }
}

/// An axis-aligned rectangle (a grid cell).
struct Rect {
    x_lo: f64,
    x_hi: f64,
    y_lo: f64,
    y_hi: f64,
}

impl Rect {
    fn contains(&self, p: [f64; 2]) -> bool {
        (self.x_lo..=self.x_hi).contains(&p[0]) && (self.y_lo..=self.y_hi).contains(&p[1])
    }

    fn distance_to_point(&self, p: [f64; 2]) -> f64 {
        let dx = (self.x_lo - p[0]).max(p[0] - self.x_hi).max(0.0);
        let dy = (self.y_lo - p[1]).max(p[1] - self.y_hi).max(0.0);
        dx.hypot(dy)
    }

    /// Euclidean distance between the rectangle and the segment `a`–`b` (0 if they meet).
    fn distance_to_segment(&self, a: [f64; 2], b: [f64; 2]) -> f64 {
        let corners = [
            [self.x_lo, self.y_lo],
            [self.x_hi, self.y_lo],
            [self.x_hi, self.y_hi],
            [self.x_lo, self.y_hi],
        ];
        if self.contains(a) || self.contains(b) {
            return 0.0;
        }
        let crosses = (0..4).any(|k| segments_cross(a, b, corners[k], corners[(k + 1) % 4]));
        if crosses {
            return 0.0;
        }
        let from_corners = corners
            .iter()
            .map(|&c| point_segment_distance(c, a, b))
            .fold(f64::INFINITY, f64::min);
        from_corners
            .min(self.distance_to_point(a))
            .min(self.distance_to_point(b))
    }
}

fn point_segment_distance(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let d = [b[0] - a[0], b[1] - a[1]];
    let len2 = d[0] * d[0] + d[1] * d[1];
    let t = if len2 > 0.0 {
        (((p[0] - a[0]) * d[0] + (p[1] - a[1]) * d[1]) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p[0] - (a[0] + d[0] * t)).hypot(p[1] - (a[1] + d[1] * t))
}

fn segments_cross(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> bool {
    let orient = |p: [f64; 2], q: [f64; 2], r: [f64; 2]| {
        (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])
    };
    let (o1, o2, o3, o4) = (
        orient(a, b, c),
        orient(a, b, d),
        orient(c, d, a),
        orient(c, d, b),
    );
    (o1 > 0.0) != (o2 > 0.0) && (o3 > 0.0) != (o4 > 0.0)
}

/// A configuration compiled for stepping.
#[derive(Debug, Clone)]
pub struct Table {
    pub(crate) radius: f64,
    /// `radius * radius`.
    pub(crate) radius2: f64,
    /// Bound for the plain-arithmetic edge pre-test: `radius2` plus a margin far above the
    /// pre-test's rounding error (≲ 4e-15·radius absolute, from the unfused dot products), so
    /// a pre-test rejection implies the exact test fails too.
    pub(crate) hit_pretest: f64,
    pub(crate) target: [f64; 2],
    pub(crate) target_radius: f64,
    pub(crate) obstacles: Vec<Obstacle>,
    pub(crate) edges: Vec<Edge>,
    pub(crate) grid: Grid,
}

impl Table {
    /// Compiles a configuration.
    pub fn new(config: &PinballConfig) -> Self {
        let mut obstacles = Vec::with_capacity(config.polygons().len());
        let mut edges = Vec::new();
        for points in config.polygons() {
            let first = edges.len();
            for (j, &p0) in points.iter().enumerate() {
                let p1 = points[(j + 1) % points.len()];
                edges.push(Edge::new(p0, p1));
            }
            let fold = |init: f64, pick: fn(&[f64; 2]) -> f64, better: fn(f64, f64) -> f64| {
                points.iter().map(pick).fold(init, better)
            };
            obstacles.push(Obstacle {
                min_x: fold(f64::INFINITY, |p| p[0], f64::min),
                max_x: fold(f64::NEG_INFINITY, |p| p[0], f64::max),
                min_y: fold(f64::INFINITY, |p| p[1], f64::min),
                max_y: fold(f64::NEG_INFINITY, |p| p[1], f64::max),
                edges: (first, edges.len()),
            });
        }
        let radius = config.ball_radius();
        let grid = Grid::new(&obstacles, &edges, radius);
        Table {
            radius,
            radius2: radius * radius,
            hit_pretest: radius * radius * (1.0 + 1e-6) + 1e-12 * radius,
            target: config.target(),
            target_radius: config.target_radius(),
            obstacles,
            edges,
            grid,
        }
    }
}
