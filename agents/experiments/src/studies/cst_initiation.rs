//! Initiation sets of a CST tree's skills trained from the demonstrations only (seed §5.3.1):
//! per node a logistic classifier (Table 3.1 settings) with the states of the node's segments
//! as positives and every other state of the pair as negatives, drawn as seed Fig. 5.8.

use std::path::{Path, PathBuf};

use super::Result;
use skillbus_dashboards::figures::{Grid, Heatmap, save};
use skillbus_learn::{InitiationClassifier, LogisticClassifier, LogisticConfig};
use skillbus_wire::msg::{Classifier, Geometry, Trajectory};

use super::chaining_figures::coverage;
use super::cst_segment::PairTree;

/// One trained classifier per tree node, in node order.
pub fn initiation_sets(
    pair: [&Trajectory; 2],
    t: &PairTree,
    bounds: &[(f64, f64)],
) -> Result<Vec<Classifier>> {
    let mut out = Vec::new();
    for node in t.tree.nodes() {
        let mut examples = Vec::new();
        for (c, chain) in t.chains.iter().enumerate() {
            for (i, seg) in chain.iter().enumerate() {
                let positive = node.members.contains(&(c, i));
                for s in pair[c].states.iter().take(seg.end).skip(seg.start) {
                    examples.push((s.clone(), positive));
                }
            }
        }
        let mut classifier = LogisticClassifier::new(bounds.to_vec(), LogisticConfig::default())?;
        classifier.add_examples(&examples)?;
        out.push(classifier.to_msg());
    }
    Ok(out)
}

/// `initiation-K-N.png` per node N of pair K: the fraction of sampled velocities at each (x, y)
/// inside the node's set.
pub fn draw_initiation_sets(
    k: usize,
    sets: &[Classifier],
    geometry: &Geometry,
    dir: &Path,
) -> Result<Vec<PathBuf>> {
    let mut files = Vec::new();
    for (n, set) in sets.iter().enumerate() {
        let grid = Grid::from_fn((0.0, 1.0), (0.0, 1.0), (100, 100), |x, y| {
            coverage(set, &[], x, y)
        })?;
        let fig = Heatmap::new(grid)
            .title(format!(
                "Pair {k}: initiation set of skill {n} (from the demonstrations)"
            ))
            .value_label("fraction of sampled velocities")
            .value_range(0.0, 1.0)
            .overlay(geometry.clone())
            .y_down(true);
        let path = dir.join(format!("initiation-{k}-{n}.png"));
        save(&fig, &path, (800, 720))?;
        files.push(path);
    }
    Ok(files)
}
