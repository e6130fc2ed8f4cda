//! CST agents' options: a tree of known skills from two demonstrations → one skill-chaining
//! option per node, parents linked as in the tree, initiation sets that accept their own
//! segments' states more than the others, and policies changed by experience replay; they
//! become converged nodes of a skill-chaining tree.
#![allow(clippy::unwrap_used)]

use skillbus_chaining::ChainingConfig;
use skillbus_cst::synthetic::abstractions;
use skillbus_cst::{
    ActionShape, CstOptionsConfig, CstSetup, Demonstration, EnvShape, TreeBuilder, chaining_options,
};

use skillbus_fixtures::cst::{VARS, params, skills};

/// The fixture's two demonstrations through `skills`, drawn from seeds 10·`seed` and 10·`seed` + 1.
fn demos(
    skills: &[skillbus_cst::synthetic::Skill],
    seed: u64,
) -> Vec<skillbus_wire::msg::Trajectory> {
    skillbus_fixtures::cst::demos(skills, seed * 10, "synthetic")
}

fn tree(seed: u64) -> (TreeBuilder, EnvShape) {
    let trajectories = demos(&skills(100 + seed), seed);
    let shape = EnvShape::infer(&trajectories).unwrap();
    let setup = CstSetup::new(&abstractions(VARS + 1, 5), &params(), &shape).unwrap();
    let mut b = TreeBuilder::new(setup);
    for t in trajectories {
        b.add(t).unwrap();
    }
    (b, shape)
}

#[test]
fn tree_nodes_become_linked_options_with_trained_sets_and_replayed_policies() {
    let (b, shape) = tree(0);
    let ActionShape::Discrete(actions) = shape.actions else {
        panic!("discrete actions expected");
    };
    let demos: Vec<Demonstration<'_>> = (0..2)
        .map(|c| Demonstration {
            trajectory: &b.trajectories()[c],
            segments: b.chain(c).unwrap(),
        })
        .collect();
    let t = b.tree();
    assert_eq!(t.nodes().len(), 3, "three known skills");
    let mut config =
        CstOptionsConfig::new(ChainingConfig::default(), shape.bounds.clone(), actions);
    // A small δ_max would restrict the sets to the demonstrations' exact states; this test
    // looks at the classifiers themselves.
    config.chaining.initiation.max_distance = 10.0;
    let mut made = chaining_options(t, &demos, &config).unwrap();
    assert_eq!(made.options.len(), t.nodes().len());
    let mut sorted = made.nodes.clone();
    sorted.sort_unstable();
    assert_eq!(sorted, vec![0, 1, 2], "each node once");
    for (i, o) in made.options.iter().enumerate() {
        let node = &t.nodes()[made.nodes[i]];
        assert_eq!(o.parent.map(|p| made.nodes[p]), node.parent, "option {i}");
        if let Some(p) = o.parent {
            assert!(p < i, "parents first");
        }
        assert!(o.positives > 0);
        assert_eq!(o.initial_value, 0.0, "the ch. 3 rule for a fresh agent");
    }
    // Each set accepts its own segments' states more often than the other states.
    for i in 0..made.options.len() {
        let members = t.nodes()[made.nodes[i]].members.clone();
        let (mut own, mut own_in, mut other, mut other_in) = (0, 0, 0, 0);
        for (c, d) in demos.iter().enumerate() {
            for (k, s) in d.segments.iter().enumerate() {
                for x in &d.trajectory.states[s.start..s.end] {
                    let inside = made.options[i].option.can_start(x).unwrap();
                    if members.contains(&(c, k)) {
                        own += 1;
                        own_in += usize::from(inside);
                    } else {
                        other += 1;
                        other_in += usize::from(inside);
                    }
                }
            }
        }
        let (f_own, f_other) = (own_in as f64 / own as f64, other_in as f64 / other as f64);
        assert!(
            f_own > 0.8 && f_own > f_other + 0.5,
            "option {i}: {own_in}/{own} own vs {other_in}/{other} other states accepted"
        );
    }
    // Replay changed every policy: without it Q is the initial constant.
    config.replay_passes = 0;
    let fresh = chaining_options(t, &demos, &config).unwrap();
    config.initial_q = -7.0;
    let low = chaining_options(t, &demos, &config).unwrap();
    for i in 0..made.options.len() {
        let q = made.options[i].option.policy().q();
        let (q0, q7) = (
            fresh.options[i].option.policy().q(),
            low.options[i].option.policy().q(),
        );
        for a in 0..actions {
            assert!(q0.weights(a).iter().all(|&w| w == 0.0), "option {i}");
            assert_eq!(q7.weights(a)[0], -7.0, "option {i}");
            assert!(q7.weights(a)[1..].iter().all(|&w| w == 0.0), "option {i}");
        }
        let moved = (0..actions).any(|a| q.weights(a) != q0.weights(a));
        assert!(moved, "option {i}: replay left Q unchanged");
    }
    // As a skill-chaining tree: converged nodes, parent links kept.
    let parents: Vec<Option<usize>> = made.options.iter().map(|o| o.parent).collect();
    let learned = made.into_learned().unwrap();
    let ct = learned.tree();
    assert_eq!(ct.nodes.len(), 3);
    assert!(ct.nodes.iter().all(|n| n.converged()));
    assert_eq!(
        ct.nodes.iter().map(|n| n.parent).collect::<Vec<_>>(),
        parents
    );
    assert_eq!(ct.events.len(), 4, "the goal and each node's set");
}

#[test]
fn mismatched_demonstrations_are_refused() {
    let (b, shape) = tree(1);
    let demos = [Demonstration {
        trajectory: &b.trajectories()[0],
        segments: b.chain(0).unwrap(),
    }];
    let config = CstOptionsConfig::new(ChainingConfig::default(), shape.bounds.clone(), 3);
    assert!(chaining_options(b.tree(), &demos, &config).is_err());
}
