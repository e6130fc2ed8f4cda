//! Running controllers on any [`Env`] to completion, recording each step with the controller
//! that produced it; and the scripted sequence runner (visit features in order, manipulate
//! each by its type), which solves the tasks when given the right order.

use skillbus_wire::msg::{Action, Transition};

use skillbus_wire::{Env, EnvError};

use crate::endpoint::{EndpointTarget, WITHDRAWN};
use crate::innate::Innate;
use crate::status::{Failure, Modality, Status};
use crate::view::RobotView;

/// One step of a run: the transition and the controller that chose its action.
#[derive(Debug, Clone, PartialEq)]
pub struct StepRecord {
    pub transition: Transition,
    pub controller: String,
    pub modality: Modality,
}

/// How running one controller ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    Done,
    Failed(Failure),
    /// The episode ended first (the goal was reached, or the step cap).
    EpisodeOver {
        terminal: bool,
    },
}

/// A controller's run within a sequence.
#[derive(Debug, Clone, PartialEq)]
pub struct ControllerRun {
    pub name: String,
    pub modality: Modality,
    /// Index of its first step in [`SequenceRun::steps`], and how many it took.
    pub first: usize,
    pub steps: usize,
    pub outcome: Outcome,
}

/// A whole scripted episode.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SequenceRun {
    pub steps: Vec<StepRecord>,
    pub controllers: Vec<ControllerRun>,
    /// The episode reached its goal.
    pub solved: bool,
    /// The controller that failed, and why (the sequence stops there).
    pub failure: Option<(String, Failure)>,
}

impl SequenceRun {
    /// Simulated seconds, for a control period of `dt`.
    pub fn time(&self, dt: f64) -> f64 {
        self.steps.len() as f64 * dt
    }
}

/// Runs `innate` from `state` until it is done, fails or the episode ends, appending its steps
/// to `run`; `state` is left at the last state.
///
/// # Errors
/// The environment refused a step (which a controller's bounded commands never cause) or
/// could not be reached.
pub fn run_controller<E: Env + ?Sized>(
    env: &mut E,
    view: &RobotView,
    innate: &mut Innate,
    state: &mut Vec<f64>,
    dt: f64,
    run: &mut SequenceRun,
) -> Result<Outcome, EnvError> {
    let name = innate.name();
    let modality = innate.modality();
    let first = run.steps.len();
    let outcome = loop {
        match innate.step(view, state, dt) {
            Status::Done => break Outcome::Done,
            Status::Failed(f) => break Outcome::Failed(f),
            Status::Running(command) => {
                let t = env.step(&Action::Continuous(command.to_vec()))?;
                *state = t.next_state.clone();
                let over = t.done().then_some(t.terminal);
                run.steps.push(StepRecord {
                    transition: t,
                    controller: name.clone(),
                    modality,
                });
                if let Some(terminal) = over {
                    run.solved |= terminal;
                    break Outcome::EpisodeOver { terminal };
                }
            }
        }
    };
    run.controllers.push(ControllerRun {
        name,
        modality,
        first,
        steps: run.steps.len() - first,
        outcome: outcome.clone(),
    });
    Ok(outcome)
}

/// The manipulation of a feature of `kind`: extend, then outwards for buttons and switches,
/// down for handles and levers; nothing for entrances.
pub fn manipulation(kind: &str) -> &'static [EndpointTarget] {
    match kind {
        "button" | "switch" => &[EndpointTarget::Extended, EndpointTarget::Outwards],
        "handle" | "lever" => &[EndpointTarget::Extended, EndpointTarget::Down],
        _ => &[],
    }
}

/// Visits `targets` (feature names) in order from the current episode's `state`: before each,
/// withdraw the endpoint if it is out, scan, and if the target was not seen but an entrance
/// was, go through the entrance and scan again; then orient, navigate, and manipulate the
/// target by its type. Stops at the first failure or when the episode ends.
///
/// # Errors
/// As [`run_controller`].
pub fn run_sequence<E: Env + ?Sized>(
    env: &mut E,
    view: &RobotView,
    targets: &[String],
    mut state: Vec<f64>,
    dt: f64,
) -> Result<SequenceRun, EnvError> {
    let mut run = SequenceRun::default();
    macro_rules! go {
        ($innate:expr) => {{
            let mut innate = $innate;
            let name = innate.name();
            match run_controller(env, view, &mut innate, &mut state, dt, &mut run)? {
                Outcome::Done => {}
                Outcome::Failed(f) => {
                    run.failure = Some((name, f));
                    return Ok(run);
                }
                Outcome::EpisodeOver { .. } => return Ok(run),
            }
        }};
    }
    for target in targets {
        let Some(feature) = view.feature(target) else {
            run.failure = Some((
                format!("navigate({target})"),
                Failure::UnknownFeature(target.clone()),
            ));
            return Ok(run);
        };
        let kind = feature.kind.clone();
        let withdrawn = nalgebra::Vector3::from(WITHDRAWN);
        if (view.endpoint(&state) - withdrawn).norm() > 0.02 {
            go!(Innate::endpoint(EndpointTarget::Withdrawn, None));
        }
        let mut seen = scan(env, view, &mut state, dt, &mut run)?;
        if !seen.contains(target) {
            let entrance = view
                .features
                .iter()
                .find(|f| f.kind == "entrance" && seen.contains(&f.name))
                .map(|f| f.name.clone());
            if let Some(entrance) = entrance {
                go!(Innate::orient(&entrance));
                go!(Innate::navigate(&entrance));
                seen = scan(env, view, &mut state, dt, &mut run)?;
            }
        }
        if let Some(failed) = run.failure.clone().or_else(|| {
            (!seen.contains(target)).then(|| {
                (
                    format!("navigate({target})"),
                    Failure::NotVisible(target.clone()),
                )
            })
        }) {
            run.failure = Some(failed);
            return Ok(run);
        }
        go!(Innate::orient(target));
        go!(Innate::navigate(target));
        for &position in manipulation(&kind) {
            go!(Innate::endpoint(position, Some(target)));
        }
    }
    Ok(run)
}

/// A scan; the names it saw (the failure, if any, is recorded in `run`).
fn scan<E: Env + ?Sized>(
    env: &mut E,
    view: &RobotView,
    state: &mut Vec<f64>,
    dt: f64,
    run: &mut SequenceRun,
) -> Result<Vec<String>, EnvError> {
    let mut scanner = Innate::scan();
    if let Outcome::Failed(f) = run_controller(env, view, &mut scanner, state, dt, run)? {
        run.failure = Some(("scan".to_owned(), f));
    }
    Ok(match scanner {
        Innate::Scan(s) => s.seen().to_vec(),
        _ => vec![],
    })
}
