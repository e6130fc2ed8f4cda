//! `demo redroom`: a scripted controller sequence in a Red Room, written as the trajectory
//! (CBOR and CSV), the controllers it ran (`controllers.csv`), and a figure of the room with
//! the robot's path, the endpoint's moves and the room's state changes marked.
//!
//! `controllers.csv` columns: `controller` (e.g. `navigate(button)`), `modality` (`scan`,
//! `orient`, `wheels`, `endpoint`), `first_step` (index of its first step in the trajectory),
//! `steps`, `seconds`, `outcome` (`done`, `episode-over`, or `failed: {why}`).
//! `trajectory.csv` is [`crate::trajectory_csv`]'s format with two more columns, `controller`
//! and `modality`, naming what chose each step's action (empty on the last state).

use std::path::{Path, PathBuf};

use skillbus_controllers::{Outcome, RobotView, SequenceRun, run_sequence};
use skillbus_dashboards::figures::{Corner, TrajectoryFigure, save_png_and_svg};
use skillbus_sim::redroom::{Noise, RedRoom, RedRoomOptions, Room};
use skillbus_wire::msg::{Geometry, Trajectory, Transition};
use skillbus_wire::{Env, codec};

use super::{Result, write_text};
use crate::{Context, ExperimentError};

/// A scripted Red Room episode.
#[derive(Debug, Clone)]
pub struct RedRoomDemo {
    pub room: Room,
    /// Feature names to visit in order (entrances are taken when a target is behind one).
    pub sequence: Vec<String>,
    pub seed: u64,
    /// Multiplies the default noise (0 for none).
    pub noise: f64,
}

/// What the demo did.
#[derive(Debug, Clone)]
pub struct DemoOutcome {
    pub run: SequenceRun,
    pub seconds: f64,
    pub written: Vec<PathBuf>,
    pub lines: Vec<String>,
}

impl RedRoomDemo {
    /// Runs the sequence from the start the seed draws and writes the outputs into `out`.
    ///
    /// # Errors
    /// The environment refused a step, or a file cannot be written.
    pub fn run(&self, out: &Path) -> Result<DemoOutcome> {
        let options = RedRoomOptions {
            noise: Noise::default().scaled(self.noise),
            ..RedRoomOptions::default()
        };
        let dt = 1.0 / options.hz;
        let mut env = RedRoom::new(self.room.clone(), options);
        let view = RobotView::from_spec(env.spec())
            .map_err(|e| ExperimentError::Invalid(e.to_string()))?;
        let obs = env
            .reset(Some(self.seed))
            .context("resetting the Red Room")?;
        let run = run_sequence(&mut env, &view, &self.sequence, obs.state, dt)
            .context("stepping the Red Room")?;
        std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;

        let steps: Vec<Transition> = run.steps.iter().map(|s| s.transition.clone()).collect();
        let trajectory = Trajectory::from_transitions(
            format!("{}-seed{}", self.room.name, self.seed),
            "controllers".to_owned(),
            self.room.name.clone(),
            &steps,
        );
        let mut written = Vec::new();
        let cbor = out.join("trajectory.cbor");
        let bytes = codec::encode(&trajectory).context("encoding the trajectory")?;
        std::fs::write(&cbor, bytes).with_context(|| format!("writing {}", cbor.display()))?;
        written.push(cbor);

        let names: Vec<&str> = env
            .spec()
            .variables
            .iter()
            .map(|v| v.name.as_str())
            .collect();
        let csv = out.join("trajectory.csv");
        write_text(
            &csv,
            &with_controllers(&crate::trajectory_csv::write(&[trajectory], &names), &run),
        )?;
        written.push(csv);
        let controllers = out.join("controllers.csv");
        write_text(&controllers, &controllers_csv(&run, dt)?)?;
        written.push(controllers);

        let figure = figure(&env, &view, &run, &self.room);
        written.extend(save_png_and_svg(&figure, out.join("redroom"), (1000, 700))?);

        let seconds = run.time(dt);
        let mut lines = vec![format!(
            "{}: {} in {seconds:.1} s of simulated time ({} steps, {} controllers)",
            self.room.name,
            if run.solved { "solved" } else { "not solved" },
            run.steps.len(),
            run.controllers.len()
        )];
        if let Some((controller, why)) = &run.failure {
            lines.push(format!("stopped at {controller}: {why}"));
        }
        for w in &written {
            lines.push(format!("wrote {}", w.display()));
        }
        Ok(DemoOutcome {
            run,
            seconds,
            written,
            lines,
        })
    }
}

/// Appends `controller,modality` to every row of a one-episode trajectory CSV.
fn with_controllers(csv: &str, run: &SequenceRun) -> String {
    let mut out = String::with_capacity(csv.len() + run.steps.len() * 24);
    for (i, line) in csv.lines().enumerate() {
        out.push_str(line);
        match i {
            0 => out.push_str(",controller,modality"),
            _ => match run.steps.get(i - 1) {
                Some(s) => {
                    out.push_str(",\"");
                    out.push_str(&s.controller.replace('"', "\"\""));
                    out.push_str("\",");
                    out.push_str(s.modality.name());
                }
                None => out.push_str(",,"),
            },
        }
        out.push('\n');
    }
    out
}

fn controllers_csv(run: &SequenceRun, dt: f64) -> Result<String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let rows = std::iter::once(
        [
            "controller",
            "modality",
            "first_step",
            "steps",
            "seconds",
            "outcome",
        ]
        .map(String::from),
    )
    .chain(run.controllers.iter().map(|c| {
        [
            c.name.clone(),
            c.modality.name().to_owned(),
            c.first.to_string(),
            c.steps.to_string(),
            format!("{:.1}", c.steps as f64 * dt),
            match &c.outcome {
                Outcome::Done => "done".to_owned(),
                Outcome::EpisodeOver { .. } => "episode-over".to_owned(),
                Outcome::Failed(f) => format!("failed: {f}"),
            },
        ]
    }));
    for row in rows {
        w.write_record(&row).context("writing controllers.csv")?;
    }
    let bytes = w
        .into_inner()
        .map_err(|e| ExperimentError::Invalid(e.to_string()))?;
    String::from_utf8(bytes).map_err(|e| ExperimentError::Invalid(e.to_string()))
}

/// The room with the base's path coloured by modality, the endpoint's path during endpoint
/// moves, the features as small circles, and every change of the room's bits marked.
fn figure(env: &RedRoom, view: &RobotView, run: &SequenceRun, room: &Room) -> TrajectoryFigure {
    let mut geometry: Geometry = env.spec().geometry.clone().unwrap_or_default();
    for f in &geometry.features.clone() {
        geometry.circles.push((f.name.clone(), f.position, 0.06));
    }
    let world_endpoint = |s: &[f64]| {
        let pose = view.pose(s);
        let e = view.endpoint(s);
        let f = pose.forward();
        let p = pose.position + f * e.x + nalgebra::Vector2::new(-f.y, f.x) * e.y;
        [p.x, p.y]
    };
    let mut segments: Vec<(String, Vec<[f64; 2]>)> = Vec::new();
    for c in &run.controllers {
        let steps = &run.steps[c.first..c.first + c.steps];
        let Some(first) = steps.first() else { continue };
        let endpoint = c.modality == skillbus_controllers::Modality::Endpoint;
        let point = |s: &[f64]| {
            if endpoint {
                world_endpoint(s)
            } else {
                let p = view.pose(s).position;
                [p.x, p.y]
            }
        };
        let mut pts = vec![point(&first.transition.state)];
        pts.extend(steps.iter().map(|s| point(&s.transition.next_state)));
        let label = if endpoint {
            "endpoint"
        } else {
            c.modality.name()
        };
        segments.push((label.to_owned(), pts));
    }
    let names = view.bit_names();
    let mut marks = Vec::new();
    for s in &run.steps {
        let before = view.bits(&s.transition.state);
        let after = view.bits(&s.transition.next_state);
        for (i, (a, b)) in before.iter().zip(&after).enumerate() {
            if a != b {
                let p = view.pose(&s.transition.next_state).position;
                let name = names.get(i).copied().unwrap_or("?");
                marks.push((
                    format!("{name} {}", if *b { "on" } else { "off" }),
                    [p.x, p.y],
                ));
            }
        }
    }
    let [x0, y0, x1, y1] = room.bounds();
    TrajectoryFigure::new(geometry, segments)
        .title(format!(
            "{}: {}",
            room.name,
            if run.solved { "solved" } else { "not solved" }
        ))
        .ranges((x0 - 0.1, x1 + 0.1), (y0 - 0.1, y1 + 0.1))
        .y_down(false)
        .legend(Corner::LowerRight)
        .marks(marks)
}
