//! Whether a door shuts anything off: a flood fill of the places the robot's centre can reach
//! with every door closed, on a 5 cm grid over the room.

use nalgebra::Vector2;

use super::room::{Room, Wall};

const CELL: f64 = 0.05;

/// Distance from `p` to the centre line of wall `w`.
pub fn wall_distance(w: &Wall, p: Vector2<f64>) -> f64 {
    let d = w.to - w.from;
    let s = ((p - w.from).dot(&d) / d.norm_squared()).clamp(0.0, 1.0);
    (p - (w.from + d * s)).norm()
}

/// With every door closed (each wall whole), can a robot of `radius` get from one side of
/// door `d` to the other? `true` when it cannot, i.e. the door separates two places.
pub fn door_separates(room: &Room, d: usize, radius: f64) -> bool {
    let door = &room.doors[d];
    let wall = &room.walls[door.wall];
    let reach = radius + wall.thickness + CELL;
    let a = door.entrance + door.entrance_normal * reach;
    let b = door.entrance - door.entrance_normal * (reach + wall.thickness);
    let [x0, y0, x1, y1] = room.bounds();
    let (nx, ny) = (
        ((x1 - x0) / CELL).ceil() as usize + 1,
        ((y1 - y0) / CELL).ceil() as usize + 1,
    );
    let centre = |i: usize, j: usize| Vector2::new(x0 + i as f64 * CELL, y0 + j as f64 * CELL);
    let free = |p: Vector2<f64>| {
        room.walls
            .iter()
            .all(|w| wall_distance(w, p) > radius + w.thickness / 2.0)
    };
    let cell_of = |p: Vector2<f64>| {
        let i = ((p.x - x0) / CELL).round();
        let j = ((p.y - y0) / CELL).round();
        (i >= 0.0 && j >= 0.0 && (i as usize) < nx && (j as usize) < ny)
            .then_some((i as usize, j as usize))
    };
    let (Some(start), Some(goal)) = (cell_of(a), cell_of(b)) else {
        // One side lies outside every wall: the door opens onto the outside.
        return true;
    };
    let mut seen = vec![false; nx * ny];
    let mut stack = vec![start];
    seen[start.1 * nx + start.0] = true;
    while let Some((i, j)) = stack.pop() {
        if (i, j) == goal {
            return false;
        }
        let neighbours = [
            (i.wrapping_sub(1), j),
            (i + 1, j),
            (i, j.wrapping_sub(1)),
            (i, j + 1),
        ];
        for (ni, nj) in neighbours {
            if ni < nx && nj < ny && !seen[nj * nx + ni] && free(centre(ni, nj)) {
                seen[nj * nx + ni] = true;
                stack.push((ni, nj));
            }
        }
    }
    true
}
