//! Vectorised stepping: many environments of one simulator process (its slots) reset and
//! stepped in one request on `sim/{env}/batch`, as Gymnasium's vector environments step.
//!
//! Steps travel column-wise (one array per field, not one map per transition) so a batch of 256
//! Pinball steps is a few dozen CBOR arrays of numbers, cheap to encode and decode in any
//! language. Each slot is an independent environment with its own episode counter and cursor:
//! a batch is exactly the single steps it contains, in slot order.

use serde::{Deserialize, Serialize};

use super::env::{Action, Observation, Transition};

/// Actions of a batch, one per stepped slot, column-wise.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub enum BatchActions {
    /// One discrete action index per row.
    Discrete(Vec<u32>),
    /// `dims` components per row, rows one after the other.
    Continuous { dims: u32, values: Vec<f64> },
}

impl Default for BatchActions {
    fn default() -> Self {
        BatchActions::Discrete(Vec::new())
    }
}

impl BatchActions {
    /// Rows held, or `None` when a continuous block is not a whole number of rows.
    pub fn rows(&self) -> Option<usize> {
        match self {
            BatchActions::Discrete(v) => Some(v.len()),
            BatchActions::Continuous { dims: 0, values } => values.is_empty().then_some(0),
            BatchActions::Continuous { dims, values } => {
                let d = *dims as usize;
                (values.len() % d == 0).then_some(values.len() / d)
            }
        }
    }

    /// The action of row `i` (`i < rows()`).
    pub fn get(&self, i: usize) -> Action {
        match self {
            BatchActions::Discrete(v) => Action::Discrete(v[i]),
            BatchActions::Continuous { dims, values } => {
                let d = *dims as usize;
                Action::Continuous(values[i * d..(i + 1) * d].to_vec())
            }
        }
    }

    /// Appends `action`; `false` (and nothing appended) when its kind or size differs from the
    /// rows already held. An empty discrete column takes a continuous action.
    pub fn push(&mut self, action: &Action) -> bool {
        match (&mut *self, action) {
            (BatchActions::Discrete(v), Action::Discrete(a)) => v.push(*a),
            (BatchActions::Discrete(v), Action::Continuous(c)) if v.is_empty() => {
                *self = BatchActions::Continuous {
                    dims: c.len() as u32,
                    values: c.clone(),
                };
            }
            (BatchActions::Continuous { dims, values }, Action::Continuous(c))
                if *dims as usize == c.len() =>
            {
                values.extend_from_slice(c)
            }
            _ => return false,
        }
        true
    }
}

/// Reset slot `slot`; `seed` as in [`super::Reset`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct SlotReset {
    pub slot: u32,
    pub seed: Option<u64>,
}

/// Steps of a batch, column-wise: row `i` steps slot `slots[i]`, which must be at episode
/// `episodes[i]`, step `ts[i]` (as [`super::StepRequest`]), with action `actions.get(i)`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize, schemars::JsonSchema)]
pub struct BatchSteps {
    pub slots: Vec<u32>,
    pub episodes: Vec<u64>,
    pub ts: Vec<u64>,
    pub actions: BatchActions,
}

impl BatchSteps {
    /// Rows, or `None` when the columns' lengths differ.
    pub fn rows(&self) -> Option<usize> {
        let n = self.slots.len();
        (self.episodes.len() == n && self.ts.len() == n && self.actions.rows() == Some(n))
            .then_some(n)
    }

    /// Appends a row; `false` when the action does not fit the column (see
    /// [`BatchActions::push`]).
    pub fn push(&mut self, slot: u32, episode: u64, t: u64, action: &Action) -> bool {
        if !self.actions.push(action) {
            return false;
        }
        self.slots.push(slot);
        self.episodes.push(episode);
        self.ts.push(t);
        true
    }
}

/// One request on `sim/{env}/batch`: resets first, then steps. A slot appears at most once.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize, schemars::JsonSchema)]
pub struct BatchRequest {
    pub resets: Vec<SlotReset>,
    pub steps: BatchSteps,
}

/// The observation a reset slot starts from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct SlotObservation {
    pub slot: u32,
    pub observation: Observation,
}

/// A slot whose reset or step was refused, and why (the reason a single step would get).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct SlotRefusal {
    pub slot: u32,
    pub reason: String,
}

/// Transitions of a batch, column-wise: row `i` is slot `slots[i]`'s transition; `states` and
/// `next_states` hold `dims` values per row.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize, schemars::JsonSchema)]
pub struct BatchTransitions {
    pub dims: u32,
    pub slots: Vec<u32>,
    pub episodes: Vec<u64>,
    pub ts: Vec<u64>,
    pub states: Vec<f64>,
    pub actions: BatchActions,
    pub rewards: Vec<f64>,
    pub next_states: Vec<f64>,
    pub terminal: Vec<bool>,
    pub truncated: Vec<bool>,
}

impl BatchTransitions {
    /// Rows, or `None` when the columns disagree.
    pub fn rows(&self) -> Option<usize> {
        let n = self.slots.len();
        let d = self.dims as usize;
        let ok = self.episodes.len() == n
            && self.ts.len() == n
            && self.states.len() == n * d
            && self.next_states.len() == n * d
            && self.actions.rows() == Some(n)
            && self.rewards.len() == n
            && self.terminal.len() == n
            && self.truncated.len() == n;
        ok.then_some(n)
    }

    /// Appends slot `slot`'s transition; `false` (nothing appended) when its state size or action
    /// does not fit the rows already held.
    pub fn push(&mut self, slot: u32, tr: &Transition) -> bool {
        if self.slots.is_empty() {
            self.dims = tr.state.len() as u32;
        }
        let d = self.dims as usize;
        if tr.state.len() != d || tr.next_state.len() != d || !self.actions.push(&tr.action) {
            return false;
        }
        self.slots.push(slot);
        self.episodes.push(tr.episode);
        self.ts.push(tr.t);
        self.states.extend_from_slice(&tr.state);
        self.rewards.push(tr.reward);
        self.next_states.extend_from_slice(&tr.next_state);
        self.terminal.push(tr.terminal);
        self.truncated.push(tr.truncated);
        true
    }

    /// Row `i` as a [`Transition`] (`i < rows()`).
    pub fn get(&self, i: usize) -> Transition {
        let d = self.dims as usize;
        Transition {
            episode: self.episodes[i],
            t: self.ts[i],
            state: self.states[i * d..(i + 1) * d].to_vec(),
            action: self.actions.get(i),
            reward: self.rewards[i],
            next_state: self.next_states[i * d..(i + 1) * d].to_vec(),
            terminal: self.terminal[i],
            truncated: self.truncated[i],
        }
    }
}

/// The reply to a [`BatchRequest`], also published on `sim/{env}/batches`: the reset slots'
/// observations, the stepped slots' transitions (in request order), and what was refused.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize, schemars::JsonSchema)]
pub struct BatchReply {
    pub observations: Vec<SlotObservation>,
    pub steps: BatchTransitions,
    pub refused: Vec<SlotRefusal>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn transitions_round_trip_through_columns() {
        let mut cols = BatchTransitions::default();
        let a = Transition::example();
        let mut b = Transition::example();
        b.t = 7;
        b.terminal = true;
        assert!(cols.push(3, &a));
        assert!(cols.push(9, &b));
        assert_eq!(cols.rows(), Some(2));
        assert_eq!(cols.get(0), a);
        assert_eq!(cols.get(1), b);
        let mut short = b.clone();
        short.state.pop();
        assert!(
            !cols.push(1, &short),
            "a state of another size does not fit"
        );
        assert!(!cols.push(
            1,
            &Transition {
                action: Action::Continuous(vec![0.5]),
                ..a.clone()
            }
        ));
        assert_eq!(cols.rows(), Some(2), "refused rows leave the columns whole");
    }

    #[test]
    fn continuous_actions_fill_an_empty_column() {
        let mut acts = BatchActions::default();
        assert!(acts.push(&Action::Continuous(vec![0.1, 0.2])));
        assert!(acts.push(&Action::Continuous(vec![0.3, 0.4])));
        assert!(!acts.push(&Action::Continuous(vec![0.3])));
        assert!(!acts.push(&Action::Discrete(1)));
        assert_eq!(acts.rows(), Some(2));
        assert_eq!(acts.get(1), Action::Continuous(vec![0.3, 0.4]));
        let ragged = BatchActions::Continuous {
            dims: 2,
            values: vec![1.0, 2.0, 3.0],
        };
        assert_eq!(ragged.rows(), None);
    }

    #[test]
    fn mismatched_step_columns_have_no_rows() {
        let mut steps = BatchSteps::default();
        assert!(steps.push(0, 1, 2, &Action::Discrete(3)));
        assert_eq!(steps.rows(), Some(1));
        steps.ts.push(9);
        assert_eq!(steps.rows(), None);
    }
}
