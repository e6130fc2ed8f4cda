//! The skill tree's bookkeeping (seed §3.2.2–3.2.3): the target-event list, and per option the
//! event it targets, its parent, and the stage it is in — gestating (off-policy learning only,
//! g episodes), learning its initiation set, or converged (its initiation set is then a target
//! event of its own).
//!
//! Node `i` is slot `i` of the underlying [`skillbus_learn::options::OptionAgent`].

use skillbus_learn::ConvergenceTest;

/// What a target event fires on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Target {
    /// The task's terminal states (T₀ of the seed).
    Goal,
    /// Entering the initiation set of this node (T = Î of a converged option).
    Initiation(usize),
}

/// An entry of the target-event list.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TargetEvent {
    pub target: Target,
    /// Nodes created to trigger it, oldest first.
    pub options: Vec<usize>,
}

impl TargetEvent {
    /// Still on the list: fewer than b_max options target it.
    pub fn open(&self, max_branching: Option<u32>) -> bool {
        max_branching.is_none_or(|b| self.options.len() < b as usize)
    }

    /// The node whose initiation set this event is, if any.
    pub fn owner(&self) -> Option<usize> {
        match self.target {
            Target::Goal => None,
            Target::Initiation(n) => Some(n),
        }
    }
}

/// Where an option is in its life.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Stage {
    /// Learning off-policy only; `best_q` is the largest task Q(s, a) seen on a transition that
    /// triggered its target (its initial Q(s, o) once admitted).
    Gestating { episodes_left: u32, best_q: f64 },
    /// Executable; its initiation set is being learned. `fresh` marks new examples this episode.
    Learning { test: ConvergenceTest, fresh: bool },
    /// Its initiation set is learned (and restricted to δ_max of a positive example).
    Converged { episode: u64 },
}

/// One option of the tree.
#[derive(Debug, Clone, PartialEq)]
pub struct SkillNode {
    /// Stable id, unique within the agent (`{prefix}o{index}`).
    pub id: String,
    /// Index of the event it targets.
    pub event: usize,
    /// The option whose initiation set it targets (`None` for the goal).
    pub parent: Option<usize>,
    pub stage: Stage,
    /// Episode (0-based) in which it was created.
    pub created: u64,
    /// States from which its target was triggered while it gestated (see
    /// [`crate::initiation`]); emptied on admission.
    pub triggers: Vec<Vec<f64>>,
    /// Q(s, o) it was admitted with.
    pub initial_value: Option<f64>,
    pub executions: u32,
    pub successes: u32,
    /// Positive examples given to its classifier.
    pub positives: usize,
    /// Versions announced so far (0: never).
    pub announced: u32,
}

impl SkillNode {
    pub fn converged(&self) -> bool {
        matches!(self.stage, Stage::Converged { .. })
    }

    pub fn gestating(&self) -> bool {
        matches!(self.stage, Stage::Gestating { .. })
    }
}

/// The nodes and the event list.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SkillTree {
    pub nodes: Vec<SkillNode>,
    pub events: Vec<TargetEvent>,
}

impl SkillTree {
    /// A tree whose only target event is the goal.
    pub fn new() -> SkillTree {
        SkillTree {
            nodes: Vec::new(),
            events: vec![TargetEvent {
                target: Target::Goal,
                options: Vec::new(),
            }],
        }
    }

    /// `node`'s ancestors, nearest first.
    pub fn ancestors(&self, node: usize) -> Vec<usize> {
        let mut out = Vec::new();
        let mut at = self.nodes.get(node).and_then(|n| n.parent);
        while let Some(p) = at {
            if out.contains(&p) {
                break; // a cycle cannot be built, but never loop on one
            }
            out.push(p);
            at = self.nodes.get(p).and_then(|n| n.parent);
        }
        out
    }

    /// The nodes a new option for `event` must not overlap (seed §3.2.3): the event's owner
    /// and its ancestors, and the options already targeting the event.
    pub fn exclusions_for(&self, event: usize) -> Vec<usize> {
        let Some(e) = self.events.get(event) else {
            return Vec::new();
        };
        let mut out = Vec::new();
        if let Some(owner) = e.owner() {
            out.push(owner);
            out.extend(self.ancestors(owner));
        }
        out.extend(e.options.iter().copied());
        out
    }

    /// Depth of a node (a root option is 0).
    pub fn depth(&self, node: usize) -> usize {
        self.ancestors(node).len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn node(event: usize, parent: Option<usize>) -> SkillNode {
        SkillNode {
            id: String::new(),
            event,
            parent,
            stage: Stage::Converged { episode: 0 },
            created: 0,
            triggers: Vec::new(),
            initial_value: None,
            executions: 0,
            successes: 0,
            positives: 0,
            announced: 0,
        }
    }

    #[test]
    fn ancestry_exclusions_and_branching() {
        // 0 → goal; 1 → I(0); 2 → I(1); 3 → I(1) (sibling of 2).
        let mut t = SkillTree::new();
        t.nodes.push(node(0, None));
        t.events[0].options.push(0);
        t.events.push(TargetEvent {
            target: Target::Initiation(0),
            options: vec![1],
        });
        t.nodes.push(node(1, Some(0)));
        t.events.push(TargetEvent {
            target: Target::Initiation(1),
            options: vec![2],
        });
        t.nodes.push(node(2, Some(1)));
        assert_eq!(t.ancestors(2), vec![1, 0]);
        assert_eq!(t.depth(0), 0);
        assert_eq!(t.exclusions_for(2), vec![1, 0, 2]);
        assert_eq!(t.exclusions_for(0), vec![0]);
        assert!(t.events[2].open(Some(3)));
        assert!(!t.events[2].open(Some(1)));
        assert!(t.events[2].open(None));
    }
}
