//! Planning on the learned model by dynamic programming (seed §6.1.1): after every
//! transition, value iteration over every state seen; a pair never tried is worth its prior
//! (0, optimistic; −3 h for basic manipulation once skills exist), and a state never seen is
//! worth 0. Rewards are −1 per second, undiscounted; the goal is worth 0.

use std::collections::HashMap;

use crate::model::Model;
use crate::state::{TaskAction, TaskState};

/// Three hours, in seconds: the starting cost of basic manipulation actions when acquired
/// skills are available (seed §6.1.1).
pub const MANIPULATION_PRIOR: f64 = -3.0 * 3600.0;

/// Settings of the planner.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlannerConfig {
    /// Step size of the model's duration estimates.
    pub alpha: f64,
    /// Start basic manipulation actions at [`MANIPULATION_PRIOR`] (when skills are given).
    pub prefer_skills: bool,
    /// The value of a pair never tried: 0 explores optimistically (seed §6.1.1); a large
    /// negative value exploits the model only (to demonstrate the learned solution).
    pub untried: f64,
    /// Value iteration stops when no value moves by more than this (seconds) …
    pub tolerance: f64,
    /// … or after this many sweeps.
    pub max_sweeps: usize,
}

impl Default for PlannerConfig {
    fn default() -> PlannerConfig {
        PlannerConfig {
            alpha: 0.1,
            prefer_skills: false,
            untried: 0.0,
            tolerance: 1e-6,
            max_sweeps: 2000,
        }
    }
}

/// The task-level learner: a model, the actions each seen state offers, and its values.
#[derive(Debug, Clone)]
pub struct Planner {
    config: PlannerConfig,
    model: Model,
    /// Actions available in each state seen, in a fixed order (ties go to the first).
    actions: HashMap<TaskState, Vec<TaskAction>>,
    /// Seen states in order of first sight (sweep order).
    order: Vec<TaskState>,
    values: HashMap<TaskState, f64>,
}

impl Planner {
    pub fn new(config: PlannerConfig) -> Planner {
        Planner {
            model: Model::new(config.alpha),
            config,
            actions: HashMap::new(),
            order: Vec::new(),
            values: HashMap::new(),
        }
    }

    pub fn model(&self) -> &Model {
        &self.model
    }

    pub fn config(&self) -> &PlannerConfig {
        &self.config
    }

    /// Changes the settings (the model and values are kept; replans).
    pub fn set_config(&mut self, config: PlannerConfig) {
        self.model.alpha = config.alpha;
        self.config = config;
        self.plan();
    }

    /// Tells the planner which actions `s` offers (what the last scan saw, the endpoint moves,
    /// the skills that apply); the latest call wins.
    pub fn offer(&mut self, s: TaskState, actions: Vec<TaskAction>) {
        if !self.actions.contains_key(&s) {
            self.order.push(s);
        }
        self.actions.insert(s, actions);
    }

    /// The states seen, in order of first sight.
    pub fn states(&self) -> &[TaskState] {
        &self.order
    }

    /// The actions `s` offers (empty for a state never offered any).
    pub fn offered(&self, s: &TaskState) -> &[TaskAction] {
        self.actions.get(s).map_or(&[], Vec::as_slice)
    }

    /// The prior value of a pair never tried.
    pub fn prior(&self, a: TaskAction) -> f64 {
        if self.config.prefer_skills && a.is_manipulation() {
            MANIPULATION_PRIOR.min(self.config.untried)
        } else {
            self.config.untried
        }
    }

    /// Q(s, a) under the current values.
    pub fn q(&self, s: &TaskState, a: &TaskAction) -> f64 {
        match self.model.get(s, a) {
            None => self.prior(*a),
            Some(o) => {
                -o.seconds
                    + o.probabilities()
                        .map(|(n, p)| p * n.map_or(0.0, |n| self.value(&n)))
                        .sum::<f64>()
            }
        }
    }

    /// V(s): the best Q of the actions `s` offers; 0 for a state never seen or offering none.
    pub fn value(&self, s: &TaskState) -> f64 {
        self.values.get(s).copied().unwrap_or(0.0)
    }

    /// The greedy action in `s` (the first of equals), if it offers any.
    pub fn choose(&self, s: &TaskState) -> Option<TaskAction> {
        let actions = self.actions.get(s)?;
        let mut best: Option<(TaskAction, f64)> = None;
        for a in actions {
            let q = self.q(s, a);
            if best.is_none_or(|(_, b)| q > b + 1e-9) {
                best = Some((*a, q));
            }
        }
        best.map(|(a, _)| a)
    }

    /// Records a transition and replans; returns the number of sweeps value iteration took.
    pub fn update(
        &mut self,
        s: TaskState,
        a: TaskAction,
        next: Option<TaskState>,
        seconds: f64,
    ) -> usize {
        self.model.record(s, a, next, seconds);
        self.plan()
    }

    /// Value iteration to convergence (Gauss–Seidel sweeps over the seen states).
    pub fn plan(&mut self) -> usize {
        for sweep in 1..=self.config.max_sweeps {
            let mut change: f64 = 0.0;
            for i in 0..self.order.len() {
                let s = self.order[i];
                let v = self
                    .actions
                    .get(&s)
                    .filter(|a| !a.is_empty())
                    .map_or(0.0, |acts| {
                        acts.iter()
                            .map(|a| self.q(&s, a))
                            .fold(f64::NEG_INFINITY, f64::max)
                    });
                change = change.max((v - self.value(&s)).abs());
                self.values.insert(s, v);
            }
            if change <= self.config.tolerance {
                return sweep;
            }
        }
        self.config.max_sweeps
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::state::Position;
    use skillbus_controllers::EndpointTarget;

    fn s(bits: u32) -> TaskState {
        TaskState {
            bits,
            position: Position::Free,
            endpoint: EndpointTarget::Withdrawn,
        }
    }

    #[test]
    fn untried_pairs_are_optimistic_and_dp_finds_the_cheaper_known_path() {
        let mut p = Planner::new(PlannerConfig::default());
        let (a, b) = (TaskAction::Navigate(0), TaskAction::Navigate(1));
        p.offer(s(0), vec![a, b]);
        // Both untried: the first wins the tie.
        assert_eq!(p.choose(&s(0)), Some(a));
        // a: 10 s to the goal. b is still untried, so worth 0: tried next.
        p.update(s(0), a, None, 10.0);
        assert_eq!(p.choose(&s(0)), Some(b));
        // b: 2 s to a state whose only action reaches the goal in 3 s: 5 s in all.
        p.offer(s(1), vec![a]);
        p.update(s(1), a, None, 3.0);
        p.update(s(0), b, Some(s(1)), 2.0);
        assert_eq!(p.choose(&s(0)), Some(b));
        assert!((p.value(&s(0)) + 5.0).abs() < 1e-9);
        assert!((p.q(&s(0), &a) + 10.0).abs() < 1e-9);
    }

    #[test]
    fn durations_move_by_alpha_and_probabilities_follow_the_counts() {
        let mut p = Planner::new(PlannerConfig::default());
        let a = TaskAction::Navigate(0);
        p.offer(s(0), vec![a]);
        p.update(s(0), a, Some(s(1)), 10.0);
        p.update(s(0), a, None, 20.0);
        let o = p.model().get(&s(0), &a).unwrap();
        assert!((o.seconds - 11.0).abs() < 1e-12, "{}", o.seconds);
        assert_eq!((o.count, o.terminal), (2, 1));
        let total: f64 = o.probabilities().map(|(_, q)| q).sum();
        assert!((total - 1.0).abs() < 1e-12);
    }

    #[test]
    fn with_skills_basic_manipulation_starts_at_three_hours() {
        let config = PlannerConfig {
            prefer_skills: true,
            ..PlannerConfig::default()
        };
        let mut p = Planner::new(config);
        let push = TaskAction::endpoint(EndpointTarget::Outwards);
        let withdraw = TaskAction::endpoint(EndpointTarget::Withdrawn);
        let skill = TaskAction::Skill(0);
        p.offer(s(0), vec![push, withdraw, skill]);
        assert_eq!(p.q(&s(0), &push), MANIPULATION_PRIOR);
        assert_eq!(p.q(&s(0), &withdraw), 0.0);
        assert_eq!(p.q(&s(0), &skill), 0.0);
        // A skill that keeps failing (back to where it started) ends up below the innate move.
        p.offer(s(0), vec![push, skill]);
        for _ in 0..3 {
            p.update(s(0), skill, Some(s(0)), 5.0);
        }
        assert_eq!(p.choose(&s(0)), Some(push));
    }
}
