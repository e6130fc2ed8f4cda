//! Shortest-path distance to a goal through free space, on a grid over the unit square.
//!
//! Cell `(i, j)` is centred at `((i + ½)/n, (j + ½)/n)`; a cell is free when its centre is, and
//! a goal cell when its centre is in the goal. Dijkstra from the goal cells over free cells,
//! 8-connected (a diagonal move only where both cells beside it are free, so paths do not cut
//! corners), with Euclidean step lengths. [`DistanceField::distance`] interpolates bilinearly
//! between the free cells around a point, so the value is continuous along a path: straight
//! line distance would lead a planner into dead ends; this one leads around the obstacles.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// Distances of the grid cells to the goal; `f64::INFINITY` for blocked or unreachable cells.
#[derive(Debug, Clone, PartialEq)]
pub struct DistanceField {
    n: usize,
    cells: Vec<f64>,
}

/// A heap entry ordered by smallest distance first (then cell index, for determinism).
#[derive(Debug, PartialEq)]
struct Entry(f64, usize);

impl Eq for Entry {}

impl Ord for Entry {
    fn cmp(&self, other: &Self) -> Ordering {
        other.0.total_cmp(&self.0).then(other.1.cmp(&self.1))
    }
}

impl PartialOrd for Entry {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl DistanceField {
    /// The field on an `n × n` grid (`n ≥ 1`) for a free-space test and a goal test of points.
    pub fn new(n: usize, free: impl Fn(f64, f64) -> bool, goal: impl Fn(f64, f64) -> bool) -> Self {
        let n = n.max(1);
        let h = 1.0 / n as f64;
        let centre = |k: usize| ((k % n) as f64 + 0.5) * h;
        let row = |k: usize| ((k / n) as f64 + 0.5) * h;
        let open: Vec<bool> = (0..n * n).map(|k| free(centre(k), row(k))).collect();
        let mut cells = vec![f64::INFINITY; n * n];
        let mut heap = BinaryHeap::new();
        for k in 0..n * n {
            if open[k] && goal(centre(k), row(k)) {
                cells[k] = 0.0;
                heap.push(Entry(0.0, k));
            }
        }
        let diagonal = h * std::f64::consts::SQRT_2;
        let ni = n as i64;
        let at = |i: i64, j: i64| -> Option<usize> {
            ((0..ni).contains(&i) && (0..ni).contains(&j)).then(|| (j * ni + i) as usize)
        };
        while let Some(Entry(d, k)) = heap.pop() {
            if d > cells[k] {
                continue;
            }
            let (i, j) = ((k % n) as i64, (k / n) as i64);
            for (di, dj) in [
                (1, 0),
                (-1, 0),
                (0, 1),
                (0, -1),
                (1, 1),
                (1, -1),
                (-1, 1),
                (-1, -1),
            ] {
                let Some(m) = at(i + di, j + dj) else {
                    continue;
                };
                if !open[m] {
                    continue;
                }
                let step = if di != 0 && dj != 0 {
                    let side_a = at(i + di, j).is_some_and(|s| open[s]);
                    let side_b = at(i, j + dj).is_some_and(|s| open[s]);
                    if !(side_a && side_b) {
                        continue;
                    }
                    diagonal
                } else {
                    h
                };
                let nd = d + step;
                if nd < cells[m] {
                    cells[m] = nd;
                    heap.push(Entry(nd, m));
                }
            }
        }
        DistanceField { n, cells }
    }

    /// Cells per side.
    pub fn size(&self) -> usize {
        self.n
    }

    /// The distance of cell `(i, j)` (column, row), infinite if blocked, unreachable or outside.
    pub fn cell(&self, i: usize, j: usize) -> f64 {
        if i < self.n && j < self.n {
            self.cells[j * self.n + i]
        } else {
            f64::INFINITY
        }
    }

    /// The distance at a point: bilinear between the finite cells of the four around it;
    /// where none is finite, the nearest finite cell within 3 cells plus the straight distance
    /// to it; infinite if there is none.
    pub fn distance(&self, x: f64, y: f64) -> f64 {
        let n = self.n as f64;
        let (u, v) = (x * n - 0.5, y * n - 0.5);
        let (i0, j0) = (u.floor(), v.floor());
        let (fu, fv) = (u - i0, v - j0);
        let mut sum = 0.0;
        let mut weight = 0.0;
        for (di, dj, w) in [
            (0.0, 0.0, (1.0 - fu) * (1.0 - fv)),
            (1.0, 0.0, fu * (1.0 - fv)),
            (0.0, 1.0, (1.0 - fu) * fv),
            (1.0, 1.0, fu * fv),
        ] {
            let d = self.at(i0 + di, j0 + dj);
            if d.is_finite() && w > 0.0 {
                sum += w * d;
                weight += w;
            }
        }
        if weight > 1e-9 {
            return sum / weight;
        }
        let (ci, cj) = ((x * n).floor(), (y * n).floor());
        let mut best = f64::INFINITY;
        for dj in -3..=3 {
            for di in -3..=3 {
                let (i, j) = (ci + f64::from(di), cj + f64::from(dj));
                let d = self.at(i, j);
                if d.is_finite() {
                    let (cx, cy) = ((i + 0.5) / n, (j + 0.5) / n);
                    best = best.min(d + (x - cx).hypot(y - cy));
                }
            }
        }
        best
    }

    /// The cell at float indices, infinite outside the grid.
    fn at(&self, i: f64, j: f64) -> f64 {
        if i < 0.0 || j < 0.0 || !i.is_finite() || !j.is_finite() {
            return f64::INFINITY;
        }
        self.cell(i as usize, j as usize)
    }

    /// The largest finite distance (0 when no cell is reachable).
    pub fn max_finite(&self) -> f64 {
        self.cells
            .iter()
            .copied()
            .filter(|d| d.is_finite())
            .fold(0.0, f64::max)
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64, tol: f64) {
        assert!((a - b).abs() <= tol, "{a} vs {b} (tolerance {tol})");
    }

    #[test]
    fn open_square_gives_grid_distances() {
        // 10 × 10 cells of 0.1; the goal is the cell centred at (0.05, 0.05).
        let f = DistanceField::new(10, |_, _| true, |x, y| x < 0.1 && y < 0.1);
        assert_eq!(f.cell(0, 0), 0.0);
        close(f.cell(7, 0), 0.7, 1e-12);
        close(f.cell(3, 3), 0.3 * std::f64::consts::SQRT_2, 1e-12);
        // Three diagonal moves and two straight ones: the 8-connected path length.
        close(f.cell(5, 3), 0.3 * std::f64::consts::SQRT_2 + 0.2, 1e-12);
        // Between cell centres the value is interpolated.
        close(f.distance(0.1, 0.05), 0.05, 1e-12);
        close(f.max_finite(), 0.9 * std::f64::consts::SQRT_2, 1e-12);
    }

    #[test]
    fn walls_force_the_way_round() {
        // A wall x ∈ [0.4, 0.6) from the bottom up to y = 0.8 between the start (left) and the
        // goal (right): the path goes over the top, through cells centred at y = 0.85 and 0.95.
        let wall = |x: f64, y: f64| (0.4..0.6).contains(&x) && y < 0.8;
        let f = DistanceField::new(10, |x, y| !wall(x, y), |x, y| x > 0.9 && y < 0.1);
        assert!(f.cell(4, 0).is_infinite() && f.cell(5, 7).is_infinite());
        // Up the left side to row 8, across columns 4 and 5, down the right side. Each side
        // climbs 8 rows while moving 3 columns (3 diagonal and 5 straight moves; the corner rule
        // forbids the diagonals into and out of the gap), and the gap takes 3 straight moves.
        let s2 = std::f64::consts::SQRT_2;
        let expected = 2.0 * (3.0 * s2 * 0.1 + 5.0 * 0.1) + 0.3;
        close(f.cell(0, 0), expected, 1e-12);
        // Far longer than the straight line the wall blocks.
        assert!(f.distance(0.05, 0.05) > 2.0 * 0.9);
        // A walled-off pocket is unreachable.
        let pocket = |x: f64, y: f64| (0.0..0.3).contains(&x) && y > 0.7;
        let ring =
            |x: f64, y: f64| pocket(x, y) && !((0.1..0.2).contains(&x) && (0.8..0.9).contains(&y));
        let g = DistanceField::new(10, |x, y| !ring(x, y), |x, y| x > 0.9 && y < 0.1);
        assert!(g.cell(1, 8).is_infinite());
        assert!(g.cell(4, 8).is_finite());
    }

    #[test]
    fn points_in_blocked_cells_use_the_nearest_free_cell() {
        let f = DistanceField::new(10, |x, _| x < 0.5, |x, _| x < 0.1);
        // (0.75, 0.55): every surrounding cell is blocked; the nearest free is column 4.
        let d = f.distance(0.75, 0.55);
        close(d, f.cell(4, 5) + 0.3, 1e-12);
        assert!(f.distance(0.99, 0.5).is_infinite());
    }
}
