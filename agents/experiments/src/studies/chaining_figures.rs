//! The figures of one skill-chaining run: its last episode with each option's steps in its own
//! colour (seed Fig. 3.5), and the initiation set of every option used there as an (x, y)
//! density over sampled velocities ẋ, ẏ ∈ {−1, −½, 0, ½, 1} (seed Fig. 3.6).

use std::path::{Path, PathBuf};

use super::Result;
use skillbus_chaining::{ChainingAgent, TracePoint};
use skillbus_dashboards::figures::{Corner, Grid, Heatmap, TrajectoryFigure, save};
use skillbus_learn::classifier::accepts;
use skillbus_wire::msg::{Classifier, Geometry};

/// Label of the steps the task policy took with primitive actions.
const PRIMITIVE: &str = "primitive";

/// What the figures need from the run, taken when its last episode ends.
#[derive(Debug, Clone)]
pub struct Sample {
    geometry: Geometry,
    /// The path split where the acting option changes: (label, points).
    segments: Vec<(String, Vec<[f64; 2]>)>,
    /// Each option used on the path: its id, its initiation classifier, and those of the
    /// options its set excludes (siblings, ancestors).
    sets: Vec<(String, Classifier, Vec<Classifier>)>,
}

impl Sample {
    pub fn capture(agent: &ChainingAgent, path: Vec<TracePoint>, geometry: Geometry) -> Sample {
        let nodes = &agent.tree().nodes;
        let label = |o: Option<usize>| {
            o.and_then(|i| nodes.get(i))
                .map_or_else(|| PRIMITIVE.to_owned(), |n| n.id.clone())
        };
        let mut segments: Vec<(String, Vec<[f64; 2]>)> = Vec::new();
        let mut used = Vec::new();
        for (k, p) in path.iter().enumerate() {
            let xy = [p.state[0], p.state[1]];
            let l = label(p.option);
            match segments.last_mut() {
                Some((last, pts)) if *last == l => pts.push(xy),
                _ => {
                    // Start the new segment where the previous one ended, so the path is unbroken.
                    let mut pts = Vec::new();
                    if k > 0 {
                        pts.push([path[k - 1].state[0], path[k - 1].state[1]]);
                    }
                    pts.push(xy);
                    segments.push((l, pts));
                }
            }
            if let Some(o) = p.option
                && !used.contains(&o)
            {
                used.push(o);
            }
        }
        let options = agent.options();
        let wire = |i: usize| options.option(i).ok().map(|o| o.initiation().to_msg());
        let sets = used
            .into_iter()
            .filter_map(|i| {
                let own = wire(i)?;
                let excluded = options
                    .links(i)
                    .map(|l| l.excluded.into_iter().filter_map(wire).collect())
                    .unwrap_or_default();
                Some((nodes.get(i)?.id.clone(), own, excluded))
            })
            .collect();
        Sample {
            geometry,
            segments,
            sets,
        }
    }
}

/// Fraction of the 25 sampled velocities at (x, y) inside the effective set.
pub(super) fn coverage(own: &Classifier, excluded: &[Classifier], x: f64, y: f64) -> f64 {
    const V: [f64; 5] = [-1.0, -0.5, 0.0, 0.5, 1.0];
    let inside = |c: &Classifier, s: &[f64]| accepts(c, s).unwrap_or(false);
    let mut n = 0;
    for vx in V {
        for vy in V {
            let s = [x, y, vx, vy];
            if inside(own, &s) && !excluded.iter().any(|e| inside(e, &s)) {
                n += 1;
            }
        }
    }
    f64::from(n) / 25.0
}

/// Writes `trajectory.png` and `initiation-{id}.png` per option into `dir`.
pub fn draw_sample(s: &Sample, dir: &Path) -> Result<Vec<PathBuf>> {
    let mut files = Vec::new();
    let fig = TrajectoryFigure::new(s.geometry.clone(), s.segments.clone())
        .title("Sample solution trajectory (last episode of the sample run)")
        .legend(Corner::UpperRight);
    let path = dir.join("trajectory.png");
    save(&fig, &path, (800, 800))?;
    files.push(path);
    for (id, own, excluded) in &s.sets {
        let grid = Grid::from_fn((0.0, 1.0), (0.0, 1.0), (100, 100), |x, y| {
            coverage(own, excluded, x, y)
        })?;
        let fig = Heatmap::new(grid)
            .title(format!("Initiation set of {id}"))
            .value_label("fraction of sampled velocities")
            .value_range(0.0, 1.0)
            .overlay(s.geometry.clone())
            .y_down(true);
        let path = dir.join(format!("initiation-{id}.png"));
        save(&fig, &path, (800, 720))?;
        files.push(path);
    }
    Ok(files)
}
