//! Options made outside skill chaining (e.g. from demonstrations by CST, seed §5.3.1) handed to
//! a skill-chaining agent as [`LearnedOptions`]: each with its parent in the tree, its initial
//! task value Q(s, o), and an initiation set considered converged (so it is a target event at
//! once and other options can chain to it, as the agent's own converged options are).
//!
//! [`option_abstraction`] and [`initiation_classifier`] build what the agent's own options use
//! (the whole state under the option basis of Table 3.1; the logistic classifier of §3.3.1), so
//! that given and discovered options are alike.

use skillbus_learn::options::{OptionLinks, SkillOption, TakenOption};
use skillbus_learn::{LogisticClassifier, LogisticConfig};
use skillbus_wire::msg::{Abstraction, FourierKind, FourierSpec, StateFeature};

use crate::agent::LearnedOptions;
use crate::config::{ChainingConfig, InitiationConfig};
use crate::error::ChainingError;
use crate::tree::{SkillNode, SkillTree, Stage, Target, TargetEvent};

/// One option to give an agent.
#[derive(Debug)]
pub struct GivenOption {
    /// Skill id (unique among the options given).
    pub id: String,
    /// Its policy, initiation classifier (used as converged: not trained further) and
    /// termination; the target comes from `parent`.
    pub option: SkillOption,
    /// Index of an *earlier* entry whose initiation set is this option's target; `None`: the
    /// goal.
    pub parent: Option<usize>,
    /// Q(s, o) it is admitted with.
    pub initial_value: f64,
    /// Positive examples its classifier was trained on (bookkeeping, as [`SkillNode::positives`]).
    pub positives: usize,
}

impl LearnedOptions {
    /// Options from a list whose parents come before their children. Node `i` of the tree is
    /// entry `i`: every option is admitted with its initial value, converged (its initiation
    /// set an open target event), targets its parent's set (or the goal), and excludes the sets
    /// of its ancestors and of the earlier entries with the same parent (seed §3.2.3), as an
    /// option the agent had created in this order would.
    ///
    /// # Errors
    /// A parent that is not an earlier entry.
    pub fn from_given(given: Vec<GivenOption>) -> Result<LearnedOptions, ChainingError> {
        let mut tree = SkillTree::new();
        let mut options = Vec::with_capacity(given.len());
        for (i, g) in given.into_iter().enumerate() {
            let event = match g.parent {
                None => 0,
                Some(p) if p < i => tree
                    .events
                    .iter()
                    .position(|e| e.target == Target::Initiation(p))
                    .ok_or_else(|| ChainingError::Parameter(format!("no event for node {p}")))?,
                Some(p) => {
                    return Err(ChainingError::Parameter(format!(
                        "given option {i} ({}) has parent {p}, not an earlier entry",
                        g.id
                    )));
                }
            };
            let excluded = tree.exclusions_for(event);
            tree.events[event].options.push(i);
            tree.nodes.push(SkillNode {
                id: g.id,
                event,
                parent: g.parent,
                stage: Stage::Converged { episode: 0 },
                created: 0,
                triggers: Vec::new(),
                initial_value: Some(g.initial_value),
                executions: 0,
                successes: 0,
                positives: g.positives,
                announced: 0,
            });
            tree.events.push(TargetEvent {
                target: Target::Initiation(i),
                options: Vec::new(),
            });
            options.push(TakenOption {
                option: g.option,
                links: OptionLinks {
                    target: g.parent,
                    excluded,
                },
                admitted: true,
            });
        }
        Ok(LearnedOptions { tree, options })
    }
}

/// The abstraction a [`crate::ChainingAgent`]'s options learn in (its
/// `option_abstraction()`): every state variable within `bounds`, full Fourier basis of order
/// `cfg.option.order`.
pub fn option_abstraction(bounds: &[(f64, f64)], cfg: &ChainingConfig) -> Abstraction {
    Abstraction {
        name: "full-state".into(),
        features: (0..bounds.len() as u32).map(StateFeature::Var).collect(),
        bounds: bounds.to_vec(),
        actions: None,
        fourier: FourierSpec {
            order: cfg.option.order,
            kind: FourierKind::Full,
        },
    }
}

/// An untrained initiation classifier with the agent's settings (Table 3.1: degree, η, sweeps,
/// class weights), scaling states by `bounds`.
///
/// # Errors
/// Bad bounds or settings.
pub fn initiation_classifier(
    bounds: &[(f64, f64)],
    i: &InitiationConfig,
) -> Result<LogisticClassifier, ChainingError> {
    Ok(LogisticClassifier::new(
        bounds.to_vec(),
        LogisticConfig {
            degree: i.degree,
            learning_rate: i.learning_rate,
            sweeps_per_point: i.sweeps,
            weighting: i.weighting.into(),
            max_distance: None,
        },
    )?)
}

/// The seed of a given-options agent in run `run_seed` of an experiment: a stream of its own
/// (the run seed mixed with the salt "given_op"), so that the agent given the options does not
/// replay the draws of the agent that learned them.
pub fn given_seed(run_seed: u64) -> u64 {
    skillbus_learn::run::splitmix64_mix(run_seed ^ 0x6769_7665_6e5f_6f70)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use crate::ChainingAgent;
    use skillbus_learn::options::{EpisodeEnd, OptionPolicy, OptionPolicyConfig};
    use skillbus_learn::{AbstractionMap, InitiationClassifier};
    use skillbus_sim::pinball::{Pinball, PinballConfig, PinballOptions};
    use skillbus_wire::Env;

    fn env() -> Pinball {
        let table = PinballConfig::resolve("simple").unwrap();
        Pinball::new(table, PinballOptions::default())
    }

    fn option(bounds: &[(f64, f64)], cfg: &ChainingConfig, name: &str) -> SkillOption {
        let map = AbstractionMap::new(&option_abstraction(bounds, cfg), bounds.len(), 5).unwrap();
        let policy = OptionPolicy::new(
            map,
            OptionPolicyConfig {
                alpha: cfg.option.alpha,
                gamma: cfg.option.gamma,
                epsilon: cfg.option.epsilon,
            },
            1,
        )
        .unwrap();
        let mut c = initiation_classifier(bounds, &cfg.initiation).unwrap();
        c.add_examples(&[
            (vec![0.5, 0.5, 0.0, 0.0], true),
            (vec![0.1, 0.1, 0.0, 0.0], false),
        ])
        .unwrap();
        SkillOption::new(name, policy, Box::new(c), Box::new(EpisodeEnd), 0.0, 250).unwrap()
    }

    fn bounds(env: &Pinball) -> Vec<(f64, f64)> {
        env.spec()
            .variables
            .iter()
            .map(|v| (v.low, v.high))
            .collect()
    }

    /// Option `gi` with parent `parents[i]` and initial value 100 i.
    fn given_tree(
        bounds: &[(f64, f64)],
        cfg: &ChainingConfig,
        parents: &[Option<usize>],
    ) -> Vec<GivenOption> {
        parents
            .iter()
            .enumerate()
            .map(|(i, &parent)| GivenOption {
                id: format!("g{i}"),
                option: option(bounds, cfg, &format!("g{i}")),
                parent,
                initial_value: 100.0 * i as f64,
                positives: 1,
            })
            .collect()
    }

    #[test]
    fn given_options_become_converged_linked_admitted_nodes() {
        let mut env = env();
        let mut cfg = ChainingConfig::default();
        cfg.task.max_steps = 300;
        let bounds = bounds(&env);
        let agent = ChainingAgent::new(env.spec(), cfg, 1).unwrap();
        assert_eq!(
            agent.option_abstraction(),
            &option_abstraction(&bounds, &cfg)
        );
        // 0 → goal; 1 → I(0); 2 → I(0) (sibling of 1); 3 → I(2).
        let parents = [None, Some(0), Some(0), Some(2)];
        let given = given_tree(&bounds, &cfg, &parents);
        let learned = LearnedOptions::from_given(given).unwrap();
        let t = learned.tree();
        assert_eq!(t.nodes.len(), 4);
        assert!(t.nodes.iter().all(SkillNode::converged));
        assert_eq!(
            t.nodes.iter().map(|n| n.parent).collect::<Vec<_>>(),
            parents
        );
        assert_eq!(t.events.len(), 5, "the goal and one event per node");
        assert_eq!(t.events[0].options, vec![0]);
        assert_eq!(t.nodes[2].event, t.nodes[1].event);
        assert_eq!(t.events[t.nodes[1].event].options, vec![1, 2]);
        assert_eq!(t.nodes[3].initial_value, Some(300.0));
        let mut agent = ChainingAgent::with_options(env.spec(), cfg, 1, learned).unwrap();
        let inner = agent.options();
        assert_eq!(inner.options(), 4);
        for (n, parent) in parents.iter().enumerate() {
            assert_eq!(inner.links(n).unwrap().target, *parent);
            assert!(inner.action_of(n).unwrap().is_some(), "admitted");
        }
        // Sibling 2 excludes its parent and its elder sibling; 3 excludes 2 and 0.
        assert_eq!(inner.links(2).unwrap().excluded, vec![0, 1]);
        assert_eq!(inner.links(3).unwrap().excluded, vec![2, 0]);
        // It runs, and keeps chaining on top of them.
        let report = agent.episode(&mut env, None, false).unwrap();
        assert!(report.record.steps > 0);
        assert!(agent.tree().nodes.len() >= 4);
        // A parent that is not earlier is refused.
        let bad = vec![GivenOption {
            id: "x".into(),
            option: option(&bounds, &cfg, "x"),
            parent: Some(0),
            initial_value: 0.0,
            positives: 0,
        }];
        assert!(LearnedOptions::from_given(bad).is_err());
    }

    #[test]
    fn converged_only_drops_unconverged_leaves_and_renumbers_the_links() {
        let env = env();
        let cfg = ChainingConfig::default();
        let bounds = bounds(&env);
        // 0 → goal; 1 → I(0), still learning; 2 → I(0) (sibling of 1); 3 → I(2).
        let parents = [None, Some(0), Some(0), Some(2)];
        let given = given_tree(&bounds, &cfg, &parents);
        let mut learned = LearnedOptions::from_given(given).unwrap();
        learned.tree.nodes[1].stage = Stage::Learning {
            test: skillbus_learn::ConvergenceTest::new(0.15, 2),
            fresh: false,
        };
        let kept = learned.converged_only();
        let t = kept.tree();
        let ids: Vec<&str> = t.nodes.iter().map(|n| n.id.as_str()).collect();
        assert_eq!(ids, ["g0", "g2", "g3"]);
        assert_eq!(
            t.nodes.iter().map(|n| n.parent).collect::<Vec<_>>(),
            [None, Some(0), Some(1)]
        );
        let targets: Vec<Target> = t.events.iter().map(|e| e.target).collect();
        assert_eq!(
            targets,
            [
                Target::Goal,
                Target::Initiation(0),
                Target::Initiation(1),
                Target::Initiation(2)
            ]
        );
        assert_eq!(t.events[1].options, vec![1]);
        assert_eq!(t.events[2].options, vec![2]);
        assert_eq!((t.nodes[1].event, t.nodes[2].event), (1, 2));
        assert_eq!(t.nodes[2].initial_value, Some(300.0));
        let agent = ChainingAgent::with_options(env.spec(), cfg, 1, kept).unwrap();
        let inner = agent.options();
        assert_eq!(inner.options(), 3);
        assert_eq!(
            inner.links(1).unwrap().excluded,
            vec![0],
            "the dropped sibling is gone"
        );
        assert_eq!(inner.links(2).unwrap().excluded, vec![1, 0]);
        assert_eq!(inner.links(2).unwrap().target, Some(1));
    }
}
