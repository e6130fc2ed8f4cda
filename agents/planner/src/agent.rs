//! The task agent: reads the abstract state off the robot's state, offers the planner the
//! actions available there (navigate to what the last scan saw, move the endpoint, run a skill
//! bound to the feature it faces), runs the planner's choice to completion as controllers, and
//! feeds the outcome back (seed §6.1.1–6.1.2).

use skillbus_controllers::run::{Outcome, SequenceRun, run_controller};
use skillbus_controllers::{EndpointTarget, Innate, MoveEndpoint, Replay, RobotView};
use skillbus_wire::{Env, EnvError};

use crate::planner::{Planner, PlannerConfig};
use crate::skill::SplineSkill;
use crate::state::{Position, TaskAction, TaskState, endpoint_moves};

/// One task-level decision of an episode.
#[derive(Debug, Clone, PartialEq)]
pub struct Decision {
    pub state: TaskState,
    pub action: TaskAction,
    /// e.g. `navigate(button)`, `endpoint(outwards)`, `skill(push-button)`.
    pub name: String,
    /// Simulated seconds it took (with the scan that followed it, if any).
    pub seconds: f64,
    /// Where it led (`None`: the goal).
    pub next: Option<TaskState>,
    pub succeeded: bool,
}

/// One episode: every low-level step with its controller, and the decisions.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Episode {
    pub run: SequenceRun,
    pub decisions: Vec<Decision>,
    pub solved: bool,
}

impl Episode {
    pub fn seconds(&self, dt: f64) -> f64 {
        self.run.time(dt)
    }
}

/// A skill bound to one feature of the room (by its kind).
#[derive(Debug, Clone, PartialEq)]
pub struct BoundSkill {
    pub skill: SplineSkill,
    pub feature: u16,
}

/// The robot's task-level controller.
#[derive(Debug, Clone)]
pub struct TaskAgent {
    view: RobotView,
    planner: Planner,
    skills: Vec<BoundSkill>,
    dt: f64,
}

impl TaskAgent {
    /// An agent for the robot `view` describes, with `skills` bound to every feature of their
    /// kind; `dt` is the control period.
    pub fn new(
        view: RobotView,
        config: PlannerConfig,
        skills: &[SplineSkill],
        dt: f64,
    ) -> TaskAgent {
        let bound = skills
            .iter()
            .flat_map(|s| {
                view.features
                    .iter()
                    .enumerate()
                    .filter(|(_, f)| f.kind == s.kind)
                    .map(|(i, _)| BoundSkill {
                        skill: s.clone(),
                        feature: i as u16,
                    })
                    .collect::<Vec<_>>()
            })
            .collect();
        TaskAgent {
            view,
            planner: Planner::new(config),
            skills: bound,
            dt,
        }
    }

    pub fn planner(&self) -> &Planner {
        &self.planner
    }

    pub fn planner_mut(&mut self) -> &mut Planner {
        &mut self.planner
    }

    pub fn skills(&self) -> &[BoundSkill] {
        &self.skills
    }

    pub fn view(&self) -> &RobotView {
        &self.view
    }

    fn bits(&self, state: &[f64]) -> u32 {
        self.view
            .bits(state)
            .iter()
            .enumerate()
            .fold(0, |acc, (i, b)| acc | (u32::from(*b) << i))
    }

    /// The actions `s` offers, in the order that breaks ties between equal values: what can be
    /// done here first (skills bound to the feature the robot faces, then endpoint moves), then
    /// navigations (in feature order).
    fn offered(&self, s: &TaskState, seen: &[u16]) -> Vec<TaskAction> {
        let mut out = Vec::new();
        let here = match s.position {
            Position::At(f) => Some(f),
            Position::Free => None,
        };
        let at_object = here.filter(|f| {
            self.view
                .features
                .get(usize::from(*f))
                .is_some_and(|x| x.kind != "entrance")
        });
        match at_object {
            Some(f) => {
                if s.endpoint == EndpointTarget::Withdrawn {
                    out.extend(
                        self.skills
                            .iter()
                            .enumerate()
                            .filter(|(_, b)| b.feature == f)
                            .map(|(k, _)| TaskAction::Skill(k as u16)),
                    );
                }
                out.extend(
                    endpoint_moves(s.endpoint)
                        .into_iter()
                        .map(TaskAction::endpoint),
                );
            }
            None if s.endpoint != EndpointTarget::Withdrawn => {
                out.push(TaskAction::endpoint(EndpointTarget::Withdrawn));
            }
            None => {}
        }
        if s.endpoint == EndpointTarget::Withdrawn {
            out.extend(
                seen.iter()
                    .filter(|f| Some(**f) != here)
                    .map(|f| TaskAction::Navigate(*f)),
            );
        }
        out
    }

    fn action_name(&self, a: TaskAction) -> String {
        let feature = |f: u16| {
            self.view
                .features
                .get(usize::from(f))
                .map_or("?", |x| x.name.as_str())
                .to_owned()
        };
        match a {
            TaskAction::Navigate(f) => format!("navigate({})", feature(f)),
            TaskAction::Endpoint(_) => format!(
                "endpoint({})",
                a.endpoint_target().map_or("?", EndpointTarget::name)
            ),
            TaskAction::Skill(k) => match self.skills.get(usize::from(k)) {
                Some(b) => format!("skill({} on {})", b.skill.name, feature(b.feature)),
                None => "skill(?)".to_owned(),
            },
        }
    }

    /// The nearest of the seven endpoint positions relative to feature `f`.
    fn endpoint_label(&self, f: u16, state: &[f64]) -> EndpointTarget {
        let Some(feature) = self.view.features.get(usize::from(f)) else {
            return EndpointTarget::Withdrawn;
        };
        let here = self.view.endpoint(state);
        let mut best = (EndpointTarget::Withdrawn, f64::INFINITY);
        for t in EndpointTarget::ALL {
            if let Ok(goal) =
                MoveEndpoint::new(t, Some(feature.name.clone())).goal(&self.view, state)
            {
                let d = (goal - here).norm();
                if d < best.1 {
                    best = (t, d);
                }
            }
        }
        best.0
    }

    /// Runs one episode from `state` (just reset), learning after every decision; at most
    /// `max_decisions` decisions.
    ///
    /// # Errors
    /// The environment failed (a controller's commands are always within bounds).
    pub fn run_episode<E: Env + ?Sized>(
        &mut self,
        env: &mut E,
        mut state: Vec<f64>,
        max_decisions: usize,
    ) -> Result<Episode, EnvError> {
        let mut ep = Episode::default();
        let mut position = Position::Free;
        let mut endpoint = EndpointTarget::Withdrawn;
        let (mut seen, mut over) = self.scan(env, &mut state, &mut ep.run)?;
        let mut scanned_at = (position, self.bits(&state));
        for _ in 0..max_decisions {
            if over.is_some() {
                break;
            }
            let s = TaskState {
                bits: self.bits(&state),
                position,
                endpoint,
            };
            self.planner.offer(s, self.offered(&s, &seen));
            let Some(a) = self.planner.choose(&s) else {
                break;
            };
            let first = ep.run.steps.len();
            let mut innates: Vec<Innate> = Vec::new();
            match a {
                TaskAction::Navigate(f) => {
                    let name = self.view.features[usize::from(f)].name.clone();
                    innates.push(Innate::orient(&name));
                    innates.push(Innate::navigate(&name));
                }
                TaskAction::Endpoint(_) => {
                    let target = a.endpoint_target().unwrap_or(EndpointTarget::Withdrawn);
                    let feature = match position {
                        Position::At(f) => Some(self.view.features[usize::from(f)].name.as_str()),
                        Position::Free => None,
                    };
                    innates.push(Innate::endpoint(target, feature));
                }
                TaskAction::Skill(k) => {
                    if let Some(b) = self.skills.get(usize::from(k)) {
                        let feature = &self.view.features[usize::from(b.feature)].name;
                        innates.push(Innate::Replay(Replay::new(
                            &b.skill.name,
                            feature,
                            b.skill.knots.clone(),
                        )));
                    }
                }
            }
            let mut succeeded = true;
            for mut innate in innates {
                match run_controller(
                    env,
                    &self.view,
                    &mut innate,
                    &mut state,
                    self.dt,
                    &mut ep.run,
                )? {
                    Outcome::Done => {}
                    Outcome::Failed(_) => {
                        succeeded = false;
                        break;
                    }
                    Outcome::EpisodeOver { terminal } => {
                        over = Some(terminal);
                        break;
                    }
                }
            }
            // The abstract outcome.
            match a {
                TaskAction::Navigate(f) => {
                    position = if succeeded {
                        Position::At(f)
                    } else {
                        Position::Free
                    };
                }
                TaskAction::Endpoint(_) if succeeded => {
                    endpoint = a.endpoint_target().unwrap_or(endpoint);
                }
                TaskAction::Skill(_) => {
                    if let Position::At(f) = position {
                        endpoint = self.endpoint_label(f, &state);
                    }
                }
                TaskAction::Endpoint(_) => {}
            }
            // Look around before the next navigation when something may have changed.
            let bits = self.bits(&state);
            if over.is_none()
                && endpoint == EndpointTarget::Withdrawn
                && scanned_at != (position, bits)
            {
                let (s2, o2) = self.scan(env, &mut state, &mut ep.run)?;
                seen = s2;
                over = o2;
                scanned_at = (position, bits);
            }
            let seconds = (ep.run.steps.len() - first) as f64 * self.dt;
            let next = match over {
                Some(true) => None,
                _ => Some(TaskState {
                    bits: self.bits(&state),
                    position,
                    endpoint,
                }),
            };
            self.planner.update(s, a, next, seconds);
            ep.decisions.push(Decision {
                state: s,
                action: a,
                name: self.action_name(a),
                seconds,
                next,
                succeeded,
            });
        }
        ep.solved = ep.run.solved;
        Ok(ep)
    }

    /// A scan: the features seen (indices) and whether the episode ended during it.
    fn scan<E: Env + ?Sized>(
        &self,
        env: &mut E,
        state: &mut Vec<f64>,
        run: &mut SequenceRun,
    ) -> Result<(Vec<u16>, Option<bool>), EnvError> {
        let mut scan = Innate::scan();
        let outcome = run_controller(env, &self.view, &mut scan, state, self.dt, run)?;
        let names = match &scan {
            Innate::Scan(s) => s.seen().to_vec(),
            _ => vec![],
        };
        let seen = self
            .view
            .features
            .iter()
            .enumerate()
            .filter(|(_, f)| names.contains(&f.name))
            .map(|(i, _)| i as u16)
            .collect();
        let over = match outcome {
            Outcome::EpisodeOver { terminal } => Some(terminal),
            _ => None,
        };
        Ok((seen, over))
    }
}
