//! A skill's initiation set drawn over its environment's `x`, `y` plane, as Fig. 3.6 of the
//! seed draws Pinball's: the stored classifier evaluated on an `N × N` grid over the world's
//! bounds with every other variable at 0 (clamped into its range; Pinball's velocities at
//! rest). Only for classifiers over the environment's own state variables.

use serde::Serialize;
use skillbus_bus::msg::{EnvSpec, SkillDef};
use skillbus_learn::classifier::accepts;

/// Cells per side.
pub const N: usize = 40;

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Heatmap {
    /// `[x_min, y_min, x_max, y_max]` of the grid.
    pub bounds: [f64; 4],
    pub n: usize,
    /// Row by row from `y_min`, 1 where the set accepts the cell's centre.
    pub cells: Vec<u8>,
}

/// The heatmap of `skill`'s initiation set in `spec`'s world, if it can be drawn.
pub fn heatmap(skill: &SkillDef, spec: &EnvSpec) -> Option<Heatmap> {
    let c = &skill.initiation;
    if c.inputs() != spec.variables.len() {
        return None;
    }
    let var = |n: &str| spec.variables.iter().position(|v| v.name == n);
    let (xi, yi) = (var("x")?, var("y")?);
    let bounds = spec
        .geometry
        .as_ref()
        .and_then(|g| g.bounds)
        .unwrap_or([0.0, 0.0, 1.0, 1.0]);
    let mut state: Vec<f64> = spec
        .variables
        .iter()
        .map(|v| 0.0f64.clamp(v.low.min(v.high), v.high.max(v.low)))
        .collect();
    let mut cells = Vec::with_capacity(N * N);
    for r in 0..N {
        for k in 0..N {
            state[xi] = bounds[0] + (k as f64 + 0.5) / N as f64 * (bounds[2] - bounds[0]);
            state[yi] = bounds[1] + (r as f64 + 0.5) / N as f64 * (bounds[3] - bounds[1]);
            cells.push(u8::from(accepts(c, &state).ok()?));
        }
    }
    Some(Heatmap {
        bounds,
        n: N,
        cells,
    })
}
