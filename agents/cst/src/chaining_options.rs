//! CST agents' options (seed §5.3.1): one skill-chaining option per node of a merged skill
//! tree, for a [`skillbus_chaining::ChainingAgent`] that then keeps chaining (ch. 3).
//!
//! Per node: the target is the parent's initiation set (the goal for a root); the initiation
//! set is the chaining agent's logistic classifier trained on the demonstrations only
//! (positives: the states of the node's segments, negatives: every other demonstration state,
//! [`crate::skills::initiation_examples`]), then treated as converged — restricted to δ_max of a
//! positive example and a target event at once, as the agent's own converged options are; the
//! policy is Q-learning over the agent's option basis, initialised by `replay_passes` passes of
//! experience replay over the node's demonstrated transitions (not by a least-squares fit, for
//! a fair comparison with skill chaining); Q(s, o) starts at 0, what the ch. 3 rule gives a
//! fresh agent (see [`CstOptionsConfig::value_from_returns`]).
//!
//! In replay a transition ends the option (no bootstrap, completion reward c) when it ends the
//! node's segment, reaches the goal, or enters the parent's initiation set, as an execution of
//! the option would end.

use rand::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use skillbus_chaining::given::{initiation_classifier, option_abstraction};
use skillbus_chaining::{ChainingConfig, GivenOption, LearnedOptions};
use skillbus_learn::options::{EpisodeEnd, OptionPolicy, OptionPolicyConfig, SkillOption};
use skillbus_learn::{AbstractionMap, InitiationClassifier};
use skillbus_wire::msg::Action;

use crate::error::CstError;
use crate::returns::returns;
use crate::skills::{Demonstration, initiation_examples};
use crate::tree::SkillTree;

/// How the options are made.
#[derive(Debug, Clone, PartialEq)]
pub struct CstOptionsConfig {
    /// The agent's settings: option basis, α_o, ε_o, c, s_max, the classifier, δ_max, and the
    /// task γ of the initial values.
    pub chaining: ChainingConfig,
    /// Bounds of every state variable (the environment's).
    pub bounds: Vec<(f64, f64)>,
    /// Number of discrete actions.
    pub actions: usize,
    /// Passes of experience replay over each node's transitions (the seed's 10).
    pub replay_passes: u32,
    /// Q(s, a) of every action before replay (the weight of the constant Fourier term; 0 as
    /// for the agent's own options).
    pub initial_q: f64,
    /// Admit each option with the largest demonstrated return from the start of one of its
    /// segments instead of 0. 0 is the ch. 3 rule (the largest task Q on a transition that
    /// triggered the option's target) for a fresh agent, whose task Q is 0 everywhere.
    pub value_from_returns: bool,
    /// Skill ids are `{id_prefix}n{node}`.
    pub id_prefix: String,
    /// Seed of the option policies' exploration.
    pub seed: u64,
}

impl CstOptionsConfig {
    /// The seed's values: 10 replay passes, Q and Q(s, o) starting at 0, ids `cst-n{node}`.
    pub fn new(chaining: ChainingConfig, bounds: Vec<(f64, f64)>, actions: usize) -> Self {
        CstOptionsConfig {
            initial_q: 0.0,
            value_from_returns: false,
            chaining,
            bounds,
            actions,
            replay_passes: 10,
            id_prefix: "cst-".to_owned(),
            seed: 0,
        }
    }
}

/// The options of a tree, parents before children.
#[derive(Debug)]
pub struct CstOptions {
    /// The tree node of each option.
    pub nodes: Vec<usize>,
    /// Their `parent` fields index this list.
    pub options: Vec<GivenOption>,
}

impl CstOptions {
    /// For [`skillbus_chaining::ChainingAgent::with_options`].
    ///
    /// # Errors
    /// Never for options made by [`chaining_options`] (parents come first).
    pub fn into_learned(self) -> Result<LearnedOptions, CstError> {
        LearnedOptions::from_given(self.options).map_err(|e| CstError::Request(e.to_string()))
    }
}

/// The tree's nodes in breadth-first order from the roots.
fn parents_first(tree: &SkillTree) -> Vec<usize> {
    let mut order = tree.roots();
    let mut i = 0;
    while let Some(&n) = order.get(i) {
        order.extend(tree.children(Some(n)));
        i += 1;
    }
    order
}

/// One option per node of `tree` (see the module docs); `demos[c]` is chain c of the tree.
///
/// # Errors
/// Mismatched inputs, a continuous action in a demonstration, or a failed classifier or
/// policy update.
pub fn chaining_options(
    tree: &SkillTree,
    demos: &[Demonstration<'_>],
    config: &CstOptionsConfig,
) -> Result<CstOptions, CstError> {
    if demos.len() != tree.chains() {
        return Err(CstError::Request(format!(
            "{} demonstrations for a tree of {} chains",
            demos.len(),
            tree.chains()
        )));
    }
    let cfg = &config.chaining;
    let abstraction = option_abstraction(&config.bounds, cfg);
    let map = AbstractionMap::new(&abstraction, config.bounds.len(), config.actions)?;
    let chaining = |node: usize, e: skillbus_chaining::ChainingError| CstError::Skill {
        node,
        reason: e.to_string(),
    };
    let mut seeds = ChaCha8Rng::seed_from_u64(config.seed);
    let initial_q = config.initial_q;
    let nodes = parents_first(tree);
    let mut options: Vec<GivenOption> = Vec::with_capacity(nodes.len());
    for &n in &nodes {
        let node = &tree.nodes()[n];
        let parent = match node.parent {
            None => None,
            Some(p) => nodes.iter().position(|&m| m == p),
        };
        let examples = initiation_examples(&node.members, demos);
        let positives = examples.iter().filter(|(_, y)| *y).count();
        let mut classifier =
            initiation_classifier(&config.bounds, &cfg.initiation).map_err(|e| chaining(n, e))?;
        classifier.add_examples(&examples)?;
        classifier.set_max_distance(Some(cfg.initiation.max_distance));
        let mut policy = OptionPolicy::new(
            map.clone(),
            OptionPolicyConfig {
                alpha: cfg.option.alpha,
                gamma: cfg.option.gamma,
                epsilon: cfg.option.epsilon,
            },
            seeds.next_u64(),
        )?;
        for a in 0..policy.q().actions() {
            // φ_0 = cos(0) = 1: the constant term comes first.
            if let Some(w) = policy.q_mut().weights_mut(a).first_mut() {
                *w = initial_q;
            }
        }
        let id = format!("{}n{n}", config.id_prefix);
        let name = match parent {
            None => format!("{id}: reach the goal"),
            Some(p) => format!("{id}: reach {}", options[p].id),
        };
        let mut option = SkillOption::new(
            name,
            policy,
            Box::new(classifier),
            Box::new(EpisodeEnd),
            cfg.option.completion_reward,
            cfg.tree.max_skill_steps,
        )?;
        let steps = transitions(n, &node.members, demos, parent.map(|p| &mut options[p]))?;
        let mut initial_value = if config.value_from_returns {
            f64::NEG_INFINITY
        } else {
            0.0
        };
        for &(c, k) in node.members.iter().filter(|_| config.value_from_returns) {
            let (d, s) = member(n, demos, c, k)?;
            if let Some(&r) = returns(&d.trajectory.rewards, cfg.task.gamma).get(s.start) {
                initial_value = initial_value.max(r);
            }
        }
        for _ in 0..config.replay_passes {
            for t in &steps {
                let r = option.reward(t.reward, t.ends);
                option
                    .policy_mut()
                    .learn(t.state, t.action, r, t.next, t.ends)?;
            }
        }
        options.push(GivenOption {
            id,
            option,
            parent,
            initial_value: if initial_value.is_finite() {
                initial_value
            } else {
                0.0
            },
            positives,
        });
    }
    Ok(CstOptions { nodes, options })
}

/// A demonstrated transition of a node's segment, and whether it ends the option.
struct Step<'a> {
    state: &'a [f64],
    action: u32,
    reward: f64,
    next: &'a [f64],
    ends: bool,
}

fn member<'a, 'd>(
    node: usize,
    demos: &'a [Demonstration<'d>],
    c: usize,
    k: usize,
) -> Result<(&'a Demonstration<'d>, &'d crate::segment::Segment), CstError> {
    demos
        .get(c)
        .and_then(|d| d.segments.get(k).map(|s| (d, s)))
        .ok_or_else(|| CstError::Skill {
            node,
            reason: format!("member (chain {c}, segment {k}) not in the demonstrations"),
        })
}

/// The transitions of `members`' segments in time order, each marked as ending the option when
/// it ends its segment, reaches the goal, or enters `parent`'s initiation set.
fn transitions<'d>(
    node: usize,
    members: &[(usize, usize)],
    demos: &[Demonstration<'d>],
    mut parent: Option<&mut GivenOption>,
) -> Result<Vec<Step<'d>>, CstError> {
    let mut out = Vec::new();
    let has_parent = parent.is_some();
    for &(c, k) in members {
        let (d, s) = member(node, demos, c, k)?;
        let tr = d.trajectory;
        let last = tr.states.len().saturating_sub(1);
        for t in s.start..s.end {
            let (Some(state), Some(next), Some(action), Some(&reward)) = (
                tr.states.get(t),
                tr.states.get(t + 1),
                tr.actions.get(t),
                tr.rewards.get(t),
            ) else {
                return Err(CstError::Request(format!(
                    "trajectory {} has no step {t}",
                    tr.id
                )));
            };
            let Action::Discrete(action) = *action else {
                return Err(CstError::Request(format!(
                    "trajectory {} step {t}: a continuous action for an option of discrete actions",
                    tr.id
                )));
            };
            let goal = tr.terminal && t + 1 == last;
            let entered = match parent.as_mut() {
                Some(p) => p.option.can_start(next)?,
                None => false,
            };
            let ends = goal || entered || (has_parent && t + 1 == s.end);
            out.push(Step {
                state,
                action,
                reward,
                next,
                ends,
            });
        }
    }
    Ok(out)
}
