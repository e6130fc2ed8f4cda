//! `skillbus experiment pinball-cst`: CST on the Pinball demonstration pairs (seed §5.3.1):
//! each pair segmented (the second trajectory with the alignment bias) and merged into a skill
//! tree, written as CSV and drawn as seed Fig. 5.7 (segments per trajectory, merged skills),
//! and each skill's initiation set trained from the demonstrations (Fig. 5.8).

use std::fs;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result, bail};
use clap::Args;
use skillbus_bus::Env;
use skillbus_bus::codec;
use skillbus_bus::msg::{Geometry, NoisePriorReading, Trajectory};
use skillbus_dashboards::figures::{Corner, TrajectoryFigure, save};
use skillbus_sim::pinball::{Pinball, PinballOptions};

use super::TableArgs;
use super::cst_initiation::{draw_initiation_sets, initiation_sets};
use super::cst_segment::{
    PairTree, SegmentSettings, Targets, segment_pair, segments_csv, tree_csv,
};

#[derive(Debug, Args)]
pub struct PinballCstArgs {
    #[command(flatten)]
    pub table: TableArgs,
    #[command(flatten)]
    pub demos: DemoArgs,
    /// Seed of the segmenter's resampling draws.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Output folder.
    #[arg(long, default_value = "out/pinball-cst")]
    pub out: PathBuf,
}

/// The demonstration pairs and how they are segmented (shared with `pinball-cst-agents`).
#[derive(Debug, Args)]
pub struct DemoArgs {
    /// Folder of the demonstrations (`skillbus demo pinball`): pair K is
    /// `demo-s0-K.cbor`, `demo-s1-K.cbor`.
    #[arg(long, default_value = "tests/fixtures/pinball-demos")]
    pub demos: PathBuf,
    /// Demonstration pairs to use.
    #[arg(long, default_value_t = 5)]
    pub pairs: usize,
    /// The segmenter's regression targets.
    #[arg(long, value_enum, default_value = "traces")]
    pub targets: Targets,
    /// k, the expected skill length in steps.
    #[arg(long, default_value_t = SegmentSettings::default().expected_length)]
    pub expected_length: f64,
    /// σ_v², the expected noise variance of the noise prior (seed §5.3: 15²).
    #[arg(long, default_value_t = SegmentSettings::default().sigma_v2)]
    pub sigma_v2: f64,
    /// β_v, the noise prior's sharpness (seed §5.3: 10⁻⁴; closer to 0 is flatter).
    #[arg(long, default_value_t = SegmentSettings::default().beta_v)]
    pub beta_v: f64,
    /// How σ_v² and β_v become σ² ~ InvGamma(v/2, u/2): `mode` (σ_v² its mode, v = β_v/σ_v²)
    /// or `literal` (footnote 2 as printed: v = β_v/σ_v² − 1 ≈ −1, improper; on these
    /// demonstrations every step becomes its own segment).
    #[arg(long, default_value = "mode", value_parser = parse_reading)]
    pub noise_prior: NoisePriorReading,
    /// δ of the weight prior w ~ N(0, σ²δ²I). The seed's 10⁻⁴ read as D's diagonal is 100;
    /// that puts a prior sd of 1500 on the constant weight, and a segment reaching the goal
    /// (returns ≈ +10 000) pays for it, so the goal step splits off as its own one-step
    /// segment that merges with nothing. 1000 makes the offset free.
    #[arg(long, default_value_t = 1000.0)]
    pub delta: f64,
    /// Segment the second trajectory of a pair without the alignment bias.
    #[arg(long)]
    pub no_alignment: bool,
}

impl DemoArgs {
    /// The segmentation settings, with resampling seed `seed`.
    pub fn settings(&self, seed: u64) -> SegmentSettings {
        SegmentSettings {
            targets: self.targets,
            expected_length: self.expected_length,
            delta: self.delta,
            alignment_variance: (!self.no_alignment).then_some(0.5 * 0.5),
            sigma_v2: self.sigma_v2,
            beta_v: self.beta_v,
            noise_prior: self.noise_prior,
            seed,
            ..SegmentSettings::default()
        }
    }

    /// Pair `k` (0-based): the demonstrations from the first and the second start.
    ///
    /// # Errors
    /// A missing or undecodable file.
    pub fn load_pair(&self, k: usize) -> Result<[Trajectory; 2]> {
        Ok([
            load(&self.demos.join(format!("demo-s0-{k}.cbor")))?,
            load(&self.demos.join(format!("demo-s1-{k}.cbor")))?,
        ])
    }
}

/// `mode` or `literal`.
fn parse_reading(s: &str) -> Result<NoisePriorReading, String> {
    match s {
        "mode" => Ok(NoisePriorReading::Mode),
        "literal" => Ok(NoisePriorReading::Literal),
        _ => Err(format!("`{s}`: expected `mode` or `literal`")),
    }
}

/// Reads one CBOR `Trajectory`.
fn load(path: &Path) -> Result<Trajectory> {
    let bytes = fs::read(path).with_context(|| format!("reading {}", path.display()))?;
    codec::decode_unchecked(&bytes).with_context(|| format!("decoding {}", path.display()))
}

pub fn pinball_cst(a: PinballCstArgs) -> Result<()> {
    let (table, rules) = a.table.load()?;
    let env = Pinball::new(
        table.clone(),
        PinballOptions {
            rules,
            seed: a.seed,
            max_steps: None,
        },
    );
    let spec = env.spec().clone();
    let geometry = spec.geometry.clone().unwrap_or_default();
    let bounds: Vec<(f64, f64)> = spec.variables.iter().map(|v| (v.low, v.high)).collect();
    let settings = a.demos.settings(a.seed);
    if a.demos.pairs == 0 {
        bail!("no demonstration pairs");
    }
    fs::create_dir_all(&a.out).with_context(|| format!("creating {}", a.out.display()))?;
    let mut files = Vec::new();
    let mut segments_all = String::new();
    let mut trees_all = String::from("pair,");
    for k in 0..a.demos.pairs {
        let [first, second] = a.demos.load_pair(k)?;
        let t0 = Instant::now();
        let t = segment_pair(&spec, &settings, [&first, &second])?;
        let wall = t0.elapsed().as_secs_f64();
        let lens = |c: usize| -> Vec<String> {
            let l: Vec<String> = t.chains[c].iter().map(|s| s.len().to_string()).collect();
            if l.len() > 12 {
                vec![format!("{} segments", l.len())]
            } else {
                l
            }
        };
        println!(
            "pair {}: {} steps → segments [{}], {} steps → segments [{}]; {} skills in the tree ({} roots); {wall:.2} s",
            k + 1,
            first.rewards.len(),
            lens(0).join(" "),
            second.rewards.len(),
            lens(1).join(" "),
            t.tree.nodes().len(),
            t.tree.roots().len(),
        );
        let seg = segments_csv(k + 1, [&first, &second], &t);
        let tree = tree_csv(&t);
        files.push(write(&a.out.join(format!("segments-{}.csv", k + 1)), &seg)?);
        files.push(write(&a.out.join(format!("tree-{}.csv", k + 1)), &tree)?);
        segments_all.push_str(if k == 0 {
            &seg
        } else {
            seg.split_once('\n').map_or("", |s| s.1)
        });
        for (i, line) in tree.lines().enumerate() {
            if i == 0 && k == 0 {
                trees_all.push_str(line);
                trees_all.push('\n');
            } else if i > 0 {
                trees_all.push_str(&format!("{},{line}\n", k + 1));
            }
        }
        files.extend(draw_pair(k + 1, [&first, &second], &t, &geometry, &a.out)?);
        let sets = initiation_sets([&first, &second], &t, &bounds)?;
        files.extend(draw_initiation_sets(k + 1, &sets, &geometry, &a.out)?);
    }
    files.push(write(&a.out.join("segments.csv"), &segments_all)?);
    files.push(write(&a.out.join("trees.csv"), &trees_all)?);
    for p in files {
        println!("wrote {}", p.display());
    }
    Ok(())
}

fn write(path: &Path, text: &str) -> Result<PathBuf> {
    fs::write(path, text).with_context(|| format!("writing {}", path.display()))?;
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
