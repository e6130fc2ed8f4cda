//! Planner demonstrations on a Pinball table (seed §5.3's expert, `skillbus demo pinball`):
//! every start point's demonstrations as CBOR `Trajectory` files, `trajectories.csv` (every
//! step), `demos.csv` (one row per demonstration) and the figures.

use std::path::{Path, PathBuf};
use std::time::Instant;

use skillbus_dashboards::figures::{Corner, TrajectoryFigure, save};
use skillbus_demo::{DemoConfig, Demonstration, PinballDemonstrator};
use skillbus_sim::pinball::{PinballConfig, Rules};
use skillbus_wire::codec;
use skillbus_wire::msg::Geometry;

use super::{Result, write_text};
use crate::format::DEMOS_COLUMNS;
use crate::{Context, CsvText, trajectory_csv};

/// The demonstrations to make.
#[derive(Debug, Clone)]
pub struct PinballDemos {
    pub table: PinballConfig,
    pub rules: Rules,
    pub config: DemoConfig,
    /// Demonstrations from each start point.
    pub per_start: usize,
    /// The demonstrations are a function of it.
    pub seed: u64,
    pub out: PathBuf,
}

/// What was made.
#[derive(Debug, Clone)]
pub struct DemosWritten {
    pub demonstrations: usize,
    /// Planning time of them all, in seconds.
    pub wall: f64,
    pub files: Vec<PathBuf>,
}

impl PinballDemos {
    /// Plans every demonstration (index by index, start by start), calling `on_demo` with its
    /// number, itself and its planning time in seconds, then writes the files.
    ///
    /// # Errors
    /// The planner cannot be set up, a demonstration fails, or a file cannot be written.
    pub fn run(&self, on_demo: &mut dyn FnMut(usize, &Demonstration, f64)) -> Result<DemosWritten> {
        let geometry = self.table.geometry();
        let starts = self.table.starts().len();
        let demonstrator = PinballDemonstrator::new(self.table.clone(), self.rules, self.config)?;
        let out = &self.out;
        std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
        let mut demos = Vec::new();
        let mut walls = Vec::new();
        for index in 0..self.per_start {
            for start in 0..starts {
                let t0 = Instant::now();
                let d = demonstrator.demonstrate(start, index, self.seed)?;
                let wall = t0.elapsed().as_secs_f64();
                on_demo(demos.len(), &d, wall);
                demos.push(d);
                walls.push(wall);
            }
        }
        let mut files = Vec::new();
        for d in &demos {
            let path = out.join(format!("{}.cbor", d.trajectory.id));
            let bytes = codec::encode(&d.trajectory).context("encoding a demonstration")?;
            std::fs::write(&path, bytes).with_context(|| format!("writing {}", path.display()))?;
            files.push(path);
        }
        let trajectories: Vec<_> = demos.iter().map(|d| d.trajectory.clone()).collect();
        let csv = trajectory_csv::write(&trajectories, &["x", "y", "xdot", "ydot"]);
        files.push(write(&out.join("trajectories.csv"), &csv)?);
        files.push(write(&out.join("demos.csv"), &demos_csv(&demos, &walls)?)?);
        files.extend(figures(&demos, &geometry, starts, out)?);
        Ok(DemosWritten {
            demonstrations: demos.len(),
            wall: walls.iter().sum(),
            files,
        })
    }
}

/// The header of the lines [`demo_line`] makes.
pub const DEMO_HEADER: &str = "episode  start  steps   return  goal  seconds";

/// The printed line of demonstration number `episode`, planned in `wall` seconds.
pub fn demo_line(episode: usize, d: &Demonstration, wall: f64) -> String {
    format!(
        "{episode:>7}  {:>5}  {:>5}  {:>7}  {:>4}  {wall:>7.2}",
        d.start,
        d.steps(),
        d.total_return(),
        if d.reached_goal() { "yes" } else { "no" },
    )
}

impl DemosWritten {
    /// The summary line: how many, in how long.
    pub fn line(&self) -> String {
        let (n, total) = (self.demonstrations, self.wall);
        format!(
            "{n} demonstrations in {total:.1} s ({:.2} s each)",
            total / n.max(1) as f64
        )
    }
}

fn write(path: &Path, text: &str) -> Result<PathBuf> {
    write_text(path, text)?;
    Ok(path.to_owned())
}

/// `demos.csv` (columns: [`DEMOS_COLUMNS`]).
fn demos_csv(demos: &[Demonstration], walls: &[f64]) -> Result<String> {
    let mut t = CsvText::new(&DEMOS_COLUMNS);
    for (e, (d, w)) in demos.iter().zip(walls).enumerate() {
        t.row([
            e.to_string(),
            d.trajectory.id.clone(),
            d.start.to_string(),
            d.index.to_string(),
            d.steps().to_string(),
            d.total_return().to_string(),
            d.reached_goal().to_string(),
            format!("{w:.3}"),
        ]);
    }
    Ok(t.finish()?)
}

/// The (x, y) path of a demonstration.
fn path(d: &Demonstration) -> Vec<[f64; 2]> {
    d.trajectory
        .states
        .iter()
        .filter_map(|s| Some([*s.first()?, *s.get(1)?]))
        .collect()
}

/// `demos.png` (every demonstration, coloured by start point) and `pair-K.png` per pair.
fn figures(
    demos: &[Demonstration],
    geometry: &Geometry,
    starts: usize,
    dir: &Path,
) -> Result<Vec<PathBuf>> {
    let label = |d: &Demonstration| format!("from start {}", d.start + 1);
    let all = demos.iter().map(|d| (label(d), path(d))).collect();
    let fig = TrajectoryFigure::new(geometry.clone(), all)
        .title(format!("{} planner demonstrations", demos.len()))
        .legend(Corner::UpperRight);
    let mut files = vec![dir.join("demos.png")];
    save(&fig, &files[0], (800, 800))?;
    for (k, pair) in demos.chunks(starts.max(1)).enumerate() {
        let segments = pair.iter().map(|d| (label(d), path(d))).collect();
        let steps: Vec<String> = pair.iter().map(|d| d.steps().to_string()).collect();
        let fig = TrajectoryFigure::new(geometry.clone(), segments)
            .title(format!(
                "Demonstration pair {} ({} steps)",
                k + 1,
                steps.join(" + ")
            ))
            .legend(Corner::UpperRight);
        let path = dir.join(format!("pair-{}.png", k + 1));
        save(&fig, &path, (800, 800))?;
        files.push(path);
    }
    Ok(files)
}
