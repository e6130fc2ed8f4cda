//! "Is any stored point within distance d of this state?" in about constant time: a hash grid
//! over the first (up to) four coordinates with cells of side d, so a query looks at the 3^k
//! cells around the state and measures the full Euclidean distance only to the points in them.
//! The grid is rebuilt when a query asks for another d.

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

/// Coordinates indexed.
const DIMS: usize = 4;

type Cell = [i64; DIMS];

/// A multiply–rotate hasher for cell keys (the default SipHash dominated the query time).
#[derive(Debug, Clone, Copy, Default)]
struct CellHasher(u64);

impl Hasher for CellHasher {
    fn finish(&self) -> u64 {
        self.0
    }

    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u64(u64::from(b));
        }
    }

    fn write_i64(&mut self, v: i64) {
        self.write_u64(v as u64);
    }

    fn write_u64(&mut self, v: u64) {
        self.0 = (self.0.rotate_left(5) ^ v).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }
}

type Grid = HashMap<Cell, Vec<u32>, BuildHasherDefault<CellHasher>>;

/// Points with a neighbourhood query (see the module docs).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PointIndex {
    points: Vec<Vec<f64>>,
    /// Cell side and the grid, built on the first query.
    grid: Option<(f64, Grid)>,
}

fn cell(p: &[f64], side: f64) -> Cell {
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
            grid.entry(cell(&point, *side)).or_default().push(i);
        }
        self.points.push(point);
    }

    /// Whether a point lies within Euclidean distance `d` of `state` (inclusive).
    pub fn any_within(&mut self, state: &[f64], d: f64) -> bool {
        if self.points.is_empty() || d.is_nan() || d < 0.0 {
            return false;
        }
        // A usable cell side: d itself, unless it is 0 or so small the cells overflow.
        let side = if d > 1e-9 { d } else { 1e-9 };
        if self.grid.as_ref().is_none_or(|(s, _)| *s != side) {
            let mut grid = Grid::default();
            for (i, p) in self.points.iter().enumerate() {
                grid.entry(cell(p, side)).or_default().push(i as u32);
            }
            self.grid = Some((side, grid));
        }
        let Some((_, grid)) = &self.grid else {
            return false;
        };
        let centre = cell(state, side);
        let dims = state.len().min(DIMS);
        let d2 = d * d;
        // Every offset in {-1, 0, 1}^dims, as a base-3 counter.
        for code in 0..3usize.pow(dims as u32) {
            let mut key = centre;
            let mut rest = code;
            for k in key.iter_mut().take(dims) {
                *k += (rest % 3) as i64 - 1;
                rest /= 3;
            }
            let Some(ids) = grid.get(&key) else {
                continue;
            };
            for &i in ids {
                let p = &self.points[i as usize];
                let dist2: f64 = p.iter().zip(state).map(|(a, b)| (a - b) * (a - b)).sum();
                if dist2 <= d2 {
                    return true;
                }
            }
        }
        false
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
