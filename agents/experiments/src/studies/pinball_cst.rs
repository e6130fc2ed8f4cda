//! CST on the Pinball demonstration pairs (seed §5.3.1): each pair segmented (the second
//! trajectory with the alignment bias) and merged into a skill tree, written as CSV and drawn
//! as seed Fig. 5.7 (segments per trajectory, merged skills), and each skill's initiation set
//! trained from the demonstrations (Fig. 5.8).

use std::fs;
use std::path::{Path, PathBuf};
use std::time::Instant;

use skillbus_dashboards::figures::{Corner, TrajectoryFigure, save};
use skillbus_sim::pinball::{Pinball, PinballConfig, PinballOptions, Rules};
use skillbus_wire::msg::{Geometry, Trajectory};
use skillbus_wire::{Env, codec};

use super::Result;
use super::cst_initiation::{draw_initiation_sets, initiation_sets};
use super::cst_segment::{PairTree, SegmentSettings, segment_pair, segment_rows, tree_rows};
use crate::format::{CST_TREES_COLUMNS, SEGMENTS_COLUMNS, TREE_COLUMNS};
use crate::{Context, CsvText, ExperimentError};

/// The demonstration pairs of a folder (`skillbus demo pinball`): pair k is `demo-s0-k.cbor`
/// and `demo-s1-k.cbor`, pairs `0..pairs`.
#[derive(Debug, Clone)]
pub struct DemoPairs {
    pub dir: PathBuf,
    pub pairs: usize,
}

impl DemoPairs {
    /// Pair `k` (0-based): the demonstrations from the first and the second start.
    ///
    /// # Errors
    /// A missing or undecodable file.
    pub fn load_pair(&self, k: usize) -> Result<[Trajectory; 2]> {
        Ok([
            load(&self.dir.join(format!("demo-s0-{k}.cbor")))?,
            load(&self.dir.join(format!("demo-s1-{k}.cbor")))?,
        ])
    }
}

/// Reads one CBOR `Trajectory`.
fn load(path: &Path) -> Result<Trajectory> {
    let bytes = fs::read(path).with_context(|| format!("reading {}", path.display()))?;
    codec::decode_unchecked(&bytes).with_context(|| format!("decoding {}", path.display()))
}

/// One pair's segmentation, as the study reports it while it runs.
#[derive(Debug, Clone)]
pub struct PairReport<'a> {
    /// 1-based pair number.
    pub pair: usize,
    pub trajectories: [&'a Trajectory; 2],
    pub tree: &'a PairTree,
    /// Seconds spent segmenting and merging.
    pub wall: f64,
}

impl PairReport<'_> {
    /// The line printed for the pair: each demonstration's steps and segment lengths (their
    /// count beyond 12), the tree's skills and roots, the time.
    pub fn line(&self) -> String {
        let lens = |c: usize| -> Vec<String> {
            let l: Vec<String> = self.tree.chains[c]
                .iter()
                .map(|s| s.len().to_string())
                .collect();
            if l.len() > 12 {
                vec![format!("{} segments", l.len())]
            } else {
                l
            }
        };
        format!(
            "pair {}: {} steps → segments [{}], {} steps → segments [{}]; {} skills in the tree ({} roots); {:.2} s",
            self.pair,
            self.trajectories[0].rewards.len(),
            lens(0).join(" "),
            self.trajectories[1].rewards.len(),
            lens(1).join(" "),
            self.tree.tree.nodes().len(),
            self.tree.tree.roots().len(),
            self.wall,
        )
    }
}

/// The study: the pairs, the segmentation settings, the table they were demonstrated on.
#[derive(Debug, Clone)]
pub struct PinballCst {
    pub table: PinballConfig,
    pub rules: Rules,
    pub demos: DemoPairs,
    pub settings: SegmentSettings,
    /// Seed of the table's simulator (its spec and geometry only).
    pub seed: u64,
    pub out: PathBuf,
}

impl PinballCst {
    /// Segments and merges every pair, writes `segments-K.csv`, `tree-K.csv`, `segments.csv`,
    /// `trees.csv` and the figures into `out`, calling `on_pair` after each pair; returns the
    /// files written.
    ///
    /// # Errors
    /// No pairs, a demonstration that cannot be read, segmented or drawn, a file that cannot
    /// be written.
    pub fn run(&self, on_pair: &mut dyn FnMut(&PairReport<'_>)) -> Result<Vec<PathBuf>> {
        let env = Pinball::new(
            self.table.clone(),
            PinballOptions {
                rules: self.rules,
                seed: self.seed,
                max_steps: None,
            },
        );
        let spec = env.spec().clone();
        let geometry = spec.geometry.clone().unwrap_or_default();
        let bounds: Vec<(f64, f64)> = spec.variables.iter().map(|v| (v.low, v.high)).collect();
        if self.demos.pairs == 0 {
            return Err(ExperimentError::Invalid("no demonstration pairs".into()));
        }
        let out = &self.out;
        fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
        let mut files = Vec::new();
        let mut segments_all = CsvText::new(&SEGMENTS_COLUMNS);
        let mut trees_all = CsvText::new(&CST_TREES_COLUMNS);
        for k in 0..self.demos.pairs {
            let [first, second] = self.demos.load_pair(k)?;
            let t0 = Instant::now();
            let t = segment_pair(&spec, &self.settings, [&first, &second])?;
            on_pair(&PairReport {
                pair: k + 1,
                trajectories: [&first, &second],
                tree: &t,
                wall: t0.elapsed().as_secs_f64(),
            });
            let (segments, nodes) = (segment_rows(k + 1, [&first, &second], &t), tree_rows(&t));
            let mut seg = CsvText::new(&SEGMENTS_COLUMNS);
            let mut tree = CsvText::new(&TREE_COLUMNS);
            for r in &segments {
                seg.row(r);
                segments_all.row(r);
            }
            for r in &nodes {
                tree.row(r);
                trees_all.row(std::iter::once((k + 1).to_string()).chain(r.iter().cloned()));
            }
            let (seg, tree) = (seg.finish()?, tree.finish()?);
            files.push(write(&out.join(format!("segments-{}.csv", k + 1)), &seg)?);
            files.push(write(&out.join(format!("tree-{}.csv", k + 1)), &tree)?);
            files.extend(draw_pair(k + 1, [&first, &second], &t, &geometry, out)?);
            let sets = initiation_sets([&first, &second], &t, &bounds)?;
            files.extend(draw_initiation_sets(k + 1, &sets, &geometry, out)?);
        }
        files.push(write(&out.join("segments.csv"), &segments_all.finish()?)?);
        files.push(write(&out.join("trees.csv"), &trees_all.finish()?)?);
        Ok(files)
    }
}

fn write(path: &Path, text: &str) -> Result<PathBuf> {
    super::write_text(path, text)?;
    Ok(path.to_owned())
}

/// The (x, y) points of steps `start..=end` (the next segment's first state closes the line).
fn xy(tr: &Trajectory, start: usize, end: usize) -> Vec<[f64; 2]> {
    tr.states
        .iter()
        .take(end + 1)
        .skip(start)
        .filter_map(|s| Some([*s.first()?, *s.get(1)?]))
        .collect()
}

/// `segments-K.png` (each trajectory's segments in their own colours, seed Fig. 5.7 left) and
/// `skills-K.png` (the segments coloured by the tree node they merged into).
fn draw_pair(
    k: usize,
    pair: [&Trajectory; 2],
    t: &PairTree,
    geometry: &Geometry,
    dir: &Path,
) -> Result<Vec<PathBuf>> {
    let mut by_segment = Vec::new();
    let mut by_node = Vec::new();
    for (c, (chain, nodes)) in t.chains.iter().zip(&t.nodes).enumerate() {
        for (i, (s, n)) in chain.iter().zip(nodes).enumerate() {
            let pts = xy(pair[c], s.start, s.end);
            by_segment.push((format!("start {} segment {}", c + 1, i + 1), pts.clone()));
            by_node.push((format!("skill {n}"), pts));
        }
    }
    let seg = TrajectoryFigure::new(geometry.clone(), by_segment)
        .title(format!("Pair {k}: CST segmentation of each demonstration"))
        .legend(Corner::UpperRight);
    let skills = TrajectoryFigure::new(geometry.clone(), by_node)
        .title(format!(
            "Pair {k}: merged skill tree ({} skills)",
            t.tree.nodes().len()
        ))
        .legend(Corner::UpperRight);
    let files = vec![
        dir.join(format!("segments-{k}.png")),
        dir.join(format!("skills-{k}.png")),
    ];
    save(&seg, &files[0], (800, 800))?;
    save(&skills, &files[1], (800, 800))?;
    Ok(files)
}
