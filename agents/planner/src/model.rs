//! The learned model of the task MDP: for each state–action pair seen, the counts of the
//! states it led to (and how often it ended the episode) and its mean duration in seconds.

use std::collections::HashMap;

use crate::state::{TaskAction, TaskState};

/// What one state–action pair has done so far.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Outcomes {
    /// Next states and how often each followed.
    pub next: Vec<(TaskState, u32)>,
    /// How often the action ended the episode (the goal).
    pub terminal: u32,
    pub count: u32,
    /// Duration estimate, seconds: the first duration, then moved by α towards each new one.
    pub seconds: f64,
}

impl Outcomes {
    /// Empirical probability of each next state (and of ending), summing to 1.
    pub fn probabilities(&self) -> impl Iterator<Item = (Option<TaskState>, f64)> + '_ {
        let n = f64::from(self.count.max(1));
        self.next
            .iter()
            .map(move |(s, c)| (Some(*s), f64::from(*c) / n))
            .chain((self.terminal > 0).then(|| (None, f64::from(self.terminal) / n)))
    }
}

/// Transition counts and durations of every pair tried.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    /// Step size of the duration estimates (seed §6.1.1: α = 0.1).
    pub alpha: f64,
    pairs: HashMap<(TaskState, TaskAction), Outcomes>,
}

impl Model {
    pub fn new(alpha: f64) -> Model {
        Model {
            alpha,
            pairs: HashMap::new(),
        }
    }

    /// Records that `a` in `s` took `seconds` and led to `next` (`None`: the episode ended).
    pub fn record(&mut self, s: TaskState, a: TaskAction, next: Option<TaskState>, seconds: f64) {
        let alpha = self.alpha;
        let o = self.pairs.entry((s, a)).or_default();
        o.seconds = if o.count == 0 {
            seconds
        } else {
            o.seconds + alpha * (seconds - o.seconds)
        };
        o.count += 1;
        match next {
            None => o.terminal += 1,
            Some(n) => match o.next.iter_mut().find(|(x, _)| *x == n) {
                Some((_, c)) => *c += 1,
                None => o.next.push((n, 1)),
            },
        }
    }

    pub fn get(&self, s: &TaskState, a: &TaskAction) -> Option<&Outcomes> {
        self.pairs.get(&(*s, *a))
    }

    /// Number of state–action pairs tried.
    pub fn len(&self) -> usize {
        self.pairs.len()
    }

    pub fn is_empty(&self) -> bool {
        self.pairs.is_empty()
    }
}
