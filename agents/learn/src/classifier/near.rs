//! "Is any stored point within distance d of this state?" in about constant time: a hash grid
//! over the first (up to) four coordinates with cells of side 2d, so the ball of radius d around
//! a state meets at most 2^k cells, and the full Euclidean distance is measured only to the
//! points in them. The grid is rebuilt when a query's d is larger than the grid's or less
//! than a quarter of it, so queries with two radii close to each other (a set's δ_max and a
//! smaller start radius) share one grid.

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

/// Coordinates indexed.
const DIMS: usize = 4;

/// A cell's coordinates mixed into one key. Two cells may share a key; that only merges their
/// buckets (every candidate's distance is measured), never loses a point.
fn key(cell: &[i64; DIMS]) -> u64 {
    cell.iter().fold(0x9e37_79b9_7f4a_7c15_u64, |h, &c| {
        (h.rotate_left(21) ^ (c as u64)).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95)
    })
}

/// Passes the already mixed key through (the default SipHash dominated the query time).
#[derive(Debug, Clone, Copy, Default)]
struct KeyHasher(u64);

impl Hasher for KeyHasher {
    fn finish(&self) -> u64 {
        self.0
    }

    fn write(&mut self, bytes: &[u8]) {
        for chunk in bytes.chunks(8) {
            let mut b = [0u8; 8];
            b[..chunk.len()].copy_from_slice(chunk);
            self.write_u64(u64::from_le_bytes(b));
        }
    }

    fn write_u64(&mut self, v: u64) {
        self.0 ^= v;
    }
}

type Grid = HashMap<u64, Vec<u32>, BuildHasherDefault<KeyHasher>>;

/// Points with a neighbourhood query (see the module docs).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PointIndex {
    points: Vec<Vec<f64>>,
    /// Cell side and the grid, built on the first query.
    grid: Option<(f64, Grid)>,
}

/// The cell of `p` shifted by `offset` in every coordinate.
fn cell_offset(p: &[f64], offset: f64, side: f64) -> [i64; DIMS] {
    let mut c = [0; DIMS];
    for (k, x) in c.iter_mut().zip(p) {
        *k = ((x + offset) / side).floor() as i64;
    }
    c
}

fn cell(p: &[f64], side: f64) -> [i64; DIMS] {
    let mut c = [0; DIMS];
    for (k, x) in c.iter_mut().zip(p) {
        *k = (x / side).floor() as i64;
    }
    c
}

impl PointIndex {
    pub fn new() -> PointIndex {
        PointIndex::default()
    }

    pub fn points(&self) -> &[Vec<f64>] {
        &self.points
    }

    pub fn len(&self) -> usize {
        self.points.len()
    }

    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    pub fn push(&mut self, point: Vec<f64>) {
        let i = self.points.len() as u32;
        if let Some((side, grid)) = &mut self.grid {
            grid.entry(key(&cell(&point, *side))).or_default().push(i);
        }
        self.points.push(point);
    }

    /// Removes the points within Euclidean distance `d` of `state` (inclusive); returns how many.
    /// A linear scan; the grid is rebuilt on the next query.
    pub fn remove_within(&mut self, state: &[f64], d: f64) -> usize {
        let before = self.points.len();
        let d2 = d * d;
        self.points.retain(|p| {
            p.iter()
                .zip(state)
                .map(|(a, b)| (a - b) * (a - b))
                .sum::<f64>()
                > d2
        });
        let removed = before - self.points.len();
        if removed > 0 {
            self.grid = None;
        }
        removed
    }

    /// Whether a point lies within Euclidean distance `d` of `state` (inclusive).
    pub fn any_within(&mut self, state: &[f64], d: f64) -> bool {
        if self.points.is_empty() || d.is_nan() || d < 0.0 {
            return false;
        }
        // Cells of side 2d, unless d is 0 or so small the cell indices would overflow.
        let side = 2.0 * d.max(1e-9);
        if self
            .grid
            .as_ref()
            .is_none_or(|(s, _)| *s < side || *s > 4.0 * side)
        {
            let mut grid = Grid::default();
            for (i, p) in self.points.iter().enumerate() {
                grid.entry(key(&cell(p, side))).or_default().push(i as u32);
            }
            self.grid = Some((side, grid));
        }
        let Some((side, grid)) = &self.grid else {
            return false;
        };
        let side = *side;
        let dims = state.len().min(DIMS);
        let (lo, hi) = (cell_offset(state, -d, side), cell_offset(state, d, side));
        let d2 = d * d;
        // Each coordinate's interval [x − d, x + d] lies in cells lo..=hi: two at most, three
        // when rounding puts x ± d just across a cell edge. Visit them all, odometer style.
        let mut at = lo;
        loop {
            if let Some(ids) = grid.get(&key(&at)) {
                for &i in ids {
                    let p = &self.points[i as usize];
                    let dist2: f64 = p.iter().zip(state).map(|(a, b)| (a - b) * (a - b)).sum();
                    if dist2 <= d2 {
                        return true;
                    }
                }
            }
            let mut k = 0;
            loop {
                if k == dims {
                    return false;
                }
                if at[k] < hi[k] {
                    at[k] += 1;
                    break;
                }
                at[k] = lo[k];
                k += 1;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn agrees_with_a_linear_scan(
            points in prop::collection::vec(prop::collection::vec(-1.0f64..1.0, 4), 0..60),
            queries in prop::collection::vec(prop::collection::vec(-1.2f64..1.2, 4), 1..20),
            d in 0.0f64..0.5,
        ) {
            let mut index = PointIndex::new();
            for p in &points {
                index.push(p.clone());
            }
            for q in &queries {
                let scan = points.iter().any(|p| {
                    p.iter().zip(q).map(|(a, b)| (a - b) * (a - b)).sum::<f64>() <= d * d
                });
                prop_assert_eq!(index.any_within(q, d), scan);
            }
            // Points added after the grid was built are found too.
            index.push(queries[0].clone());
            prop_assert!(index.any_within(&queries[0], d));
            // Removing those within d of a query leaves none there and all the others.
            let far = |p: &Vec<f64>, q: &[f64]| {
                p.iter().zip(q).map(|(a, b)| (a - b) * (a - b)).sum::<f64>() > d * d
            };
            let kept = index.points().iter().filter(|p| far(p, &queries[0])).count();
            let removed = index.remove_within(&queries[0], d);
            prop_assert_eq!((index.len(), removed), (kept, points.len() + 1 - kept));
            prop_assert!(!index.any_within(&queries[0], d));
            for q in &queries {
                let scan = index.points().iter().any(|p| !far(p, q));
                prop_assert_eq!(index.any_within(q, d), scan);
            }
        }
    }

    proptest! {
        #[test]
        fn two_radii_share_a_grid_and_agree_with_a_linear_scan(
            points in prop::collection::vec(prop::collection::vec(-1.0f64..1.0, 4), 0..60),
            queries in prop::collection::vec(prop::collection::vec(-1.2f64..1.2, 4), 1..20),
            d in 0.01f64..0.5,
            ratio in 0.1f64..1.0,
        ) {
            let mut index = PointIndex::new();
            for p in &points {
                index.push(p.clone());
            }
            let near = |q: &[f64], r: f64| {
                points.iter().any(|p| {
                    p.iter().zip(q).map(|(a, b)| (a - b) * (a - b)).sum::<f64>() <= r * r
                })
            };
            for q in &queries {
                prop_assert_eq!(index.any_within(q, d), near(q, d));
                prop_assert_eq!(index.any_within(q, d * ratio), near(q, d * ratio));
            }
        }
    }

    #[test]
    fn lattice_points_on_cell_edges() {
        // 0.3 - 0.1 rounds below 0.2 while 0.3 + 0.1 = 0.4 exactly: three cells per axis.
        let points: Vec<Vec<f64>> = (0..=50)
            .flat_map(|i| (0..=50).map(move |j| vec![f64::from(i) / 50.0, f64::from(j) / 50.0]))
            .filter(|p| (p[0] * 7.0 + p[1] * 3.0) % 1.0 < 0.3)
            .collect();
        let mut index = PointIndex::new();
        for p in &points {
            index.push(p.clone());
        }
        for i in 0..=50 {
            for j in 0..=50 {
                let q = [f64::from(i) / 50.0 + 0.005, f64::from(j) / 50.0];
                for d in [0.1, 0.02, 0.3] {
                    let scan = points.iter().any(|p| {
                        p.iter()
                            .zip(&q)
                            .map(|(a, b)| (a - b) * (a - b))
                            .sum::<f64>()
                            <= d * d
                    });
                    assert_eq!(index.any_within(&q, d), scan, "{q:?} {d}");
                }
            }
        }
    }

    #[test]
    fn one_dimensional_points() {
        let mut index = PointIndex::new();
        index.push(vec![0.5]);
        assert!(index.any_within(&[0.55], 0.1));
        assert!(!index.any_within(&[0.7], 0.1));
        assert!(!PointIndex::new().any_within(&[0.5], 1.0));
    }
}
