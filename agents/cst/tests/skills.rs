//! Skills out: demonstrations with known skills → one SkillDef per tree node with the right
//! abstraction, the tree as parent links, a value fit close to the generating value, a
//! continuous-action policy fit, and initiation sets true on their segments and false far away.
#![allow(clippy::unwrap_used)]

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use skillbus_cst::synthetic::abstractions;
use skillbus_cst::{ActionShape, CstSetup, EnvShape, SkillsConfig, TreeBuilder};
use skillbus_learn::FourierBasis;
use skillbus_learn::classifier::accepts;
use skillbus_wire::msg::{Action, SkillDef, Termination, Trajectory};

use skillbus_fixtures::cst::{VARS, params, skills};

/// The fixture's two demonstrations through `skills`, drawn from seeds 10·`seed` and 10·`seed` + 1.
fn demos(
    skills: &[skillbus_cst::synthetic::Skill],
    seed: u64,
) -> Vec<skillbus_wire::msg::Trajectory> {
    skillbus_fixtures::cst::demos(skills, seed * 10, "synthetic")
}

fn build(trajectories: &[Trajectory]) -> (TreeBuilder, SkillsConfig) {
    let shape = EnvShape::infer(trajectories).unwrap();
    let setup = CstSetup::new(&abstractions(VARS + 1, 5), &params(), &shape).unwrap();
    let config = SkillsConfig::new(
        "synthetic",
        "t",
        setup.merge.prior,
        shape.bounds.clone(),
        shape.actions,
    );
    let mut b = TreeBuilder::new(setup);
    for t in trajectories {
        b.add(t.clone()).unwrap();
    }
    (b, config)
}

fn value(def: &SkillDef, state: &[f64]) -> f64 {
    let x = match def.abstraction.features[0] {
        skillbus_wire::msg::StateFeature::Var(i) => state[i as usize],
        _ => unreachable!(),
    };
    let basis = FourierBasis::new(def.policy.fourier, def.abstraction.bounds.clone()).unwrap();
    let phi = basis.eval(&[x]);
    def.policy.weights[0]
        .iter()
        .zip(&phi)
        .map(|(a, b)| a * b)
        .sum()
}

#[test]
fn known_skills_become_skill_defs_linked_as_the_tree() {
    for seed in 0..3u64 {
        let skills = skills(100 + seed);
        let trajectories = demos(&skills, seed);
        let (b, config) = build(&trajectories);
        for c in 0..2 {
            let models: Vec<usize> = b.chain(c).unwrap().iter().map(|s| s.model).collect();
            assert_eq!(models, vec![0, 2, 1], "seed {seed} chain {c}");
            assert_eq!(b.nodes_of(c).unwrap(), &[2, 1, 0], "seed {seed} chain {c}");
        }
        let defs = b.skill_defs(&config).unwrap();
        assert_eq!(defs.len(), 3);
        // Node 0 is the last skill (the root), node 2 the first.
        for (node, skill) in [(2usize, 0usize), (1, 1), (0, 2)] {
            let d = &defs[node];
            assert_eq!(d.id, format!("t-n{node}"));
            assert_eq!(d.abstraction.name, format!("x{}", skills[skill].model));
            assert_eq!(d.policy.weights.len(), 3, "Q(s, a) = V(s) for 3 actions");
            assert!(d.policy.weights.iter().all(|w| w == &d.policy.weights[0]));
            assert_eq!(d.provenance.trajectories, vec!["d0", "d1"]);
            // The value fit is the generating value function (returns to the skill's end are
            // the returns to the trajectory's end here, by construction).
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let err: f64 = (0..200)
                .map(|_| {
                    let s: Vec<f64> = (0..=VARS)
                        .map(|_| rand::Rng::random::<f64>(&mut rng))
                        .collect();
                    (value(d, &s) - skills[skill].value(&s)).powi(2)
                })
                .sum::<f64>()
                / 200.0;
            assert!(
                err.sqrt() < 0.2,
                "seed {seed} node {node}: rms {}",
                err.sqrt()
            );
        }
        assert_eq!(defs[0].parent, None);
        assert_eq!(defs[0].termination, Termination::Goal);
        assert_eq!(defs[1].parent.as_deref(), Some("t-n0"));
        assert_eq!(
            defs[1].termination,
            Termination::InitiationOf("t-n0".into())
        );
        assert_eq!(defs[2].parent.as_deref(), Some("t-n1"));
        // Initiation: true on the node's own segment states, false on the states of skills
        // two places away along the demonstration.
        for (c, t) in trajectories.iter().enumerate() {
            let chain = b.chain(c).unwrap();
            for (k, s) in chain.iter().enumerate() {
                let d = &defs[b.nodes_of(c).unwrap()[k]];
                let own = &t.states[s.start..s.end];
                let inside = own
                    .iter()
                    .filter(|x| accepts(&d.initiation, x).unwrap())
                    .count();
                assert!(
                    inside as f64 >= 0.8 * own.len() as f64,
                    "seed {seed} chain {c} segment {k}: {inside}/{}",
                    own.len()
                );
                let far = &chain[2 - k.min(2)];
                if k != 1 {
                    let other = &t.states[far.start..far.end];
                    let wrong = other
                        .iter()
                        .filter(|x| accepts(&d.initiation, x).unwrap())
                        .count();
                    assert!(
                        wrong as f64 <= 0.05 * other.len() as f64,
                        "seed {seed} chain {c} segment {k}: {wrong}/{} far states accepted",
                        other.len()
                    );
                }
            }
        }
    }
}

#[test]
fn continuous_actions_get_a_ridge_policy_over_the_abstraction() {
    let skills = skills(7);
    let mut trajectories = demos(&skills, 9);
    // The demonstrated action is a smooth function of the skill's own variable.
    let (b0, _) = build(&trajectories);
    for (c, t) in trajectories.iter_mut().enumerate() {
        for s in b0.chain(c).unwrap() {
            let q = b0.setup().abstractions[s.model].name[1..]
                .parse::<usize>()
                .unwrap();
            for i in s.start..s.end {
                let x = t.states[i][q];
                t.actions[i] = Action::Continuous(vec![(3.0 * x).sin(), x * x]);
            }
        }
    }
    let (b, mut config) = build(&trajectories);
    assert_eq!(config.actions, ActionShape::Continuous(2));
    config.id_prefix = "c".into();
    let defs = b.skill_defs(&config).unwrap();
    assert_eq!(defs.len(), 3);
    for d in &defs {
        assert!(d.tags.contains(&"policy:actions".to_owned()));
        assert_eq!(
            d.policy.weights.len(),
            2,
            "one weight vector per action component"
        );
        let basis = FourierBasis::new(d.policy.fourier, d.abstraction.bounds.clone()).unwrap();
        for x in [0.1, 0.5, 0.9] {
            let phi = basis.eval(&[x]);
            let a: Vec<f64> = d
                .policy
                .weights
                .iter()
                .map(|w| w.iter().zip(&phi).map(|(p, q)| p * q).sum())
                .collect();
            assert!(
                (a[0] - (3.0 * x).sin()).abs() < 0.05,
                "{}: {a:?} at {x}",
                d.id
            );
            assert!((a[1] - x * x).abs() < 0.05, "{}: {a:?} at {x}", d.id);
        }
    }
}

#[test]
fn bad_inputs_are_refused_with_a_reason() {
    let trajectories = demos(&skills(1), 1);
    let shape = EnvShape::infer(&trajectories).unwrap();
    let mut p = params();
    p.kept_particles = 200;
    let e = CstSetup::new(&abstractions(VARS + 1, 5), &p, &shape).unwrap_err();
    assert!(e.to_string().contains("kept_particles"), "{e}");
    assert!(CstSetup::new(&[], &params(), &shape).is_err());
    let setup = CstSetup::new(&abstractions(VARS + 1, 5), &params(), &shape).unwrap();
    let mut b = TreeBuilder::new(setup);
    let mut short = trajectories[0].clone();
    short.states.iter_mut().for_each(|s| {
        s.pop();
    });
    let e = b.add(short).unwrap_err();
    assert!(e.to_string().contains("expected 5"), "{e}");
    let mut ragged = trajectories[0].clone();
    ragged.rewards.pop();
    assert!(b.add(ragged).is_err());
    assert!(b.trajectories().is_empty());
}

#[test]
fn high_dimensional_states_get_a_neighbourhood_initiation_set() {
    // 40 variables, as the Red Room has: no polynomial classifier fits.
    let dim = 40;
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let walk = |rng: &mut ChaCha8Rng, from: f64, n: usize| {
        let mut x = vec![from; dim];
        (0..n)
            .map(|_| {
                for v in &mut x {
                    *v += rand::Rng::random_range(rng, -0.01..0.01);
                }
                x.clone()
            })
            .collect::<Vec<_>>()
    };
    let mut examples: Vec<(Vec<f64>, bool)> = walk(&mut rng, 0.0, 1000)
        .into_iter()
        .map(|s| (s, true))
        .collect();
    examples.extend(walk(&mut rng, 5.0, 300).into_iter().map(|s| (s, false)));
    let c = skillbus_cst::skills::neighbourhood(&examples, &vec![(-10.0, 10.0); dim]);
    assert!(c.positives.len() <= skillbus_cst::skills::MAX_NEIGHBOURHOOD_POSITIVES);
    for (s, y) in &examples {
        // Every demonstrated state of the node is in; the others, far away, are out.
        assert_eq!(accepts(&c, s).unwrap(), *y);
    }
}
