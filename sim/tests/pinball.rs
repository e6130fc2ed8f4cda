//! Pinball through the `Env` trait: goal, duplicated polygons, bounds, determinism, random
//! starts and the step cap.

// A test crate: failing loudly is the point.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use skillbus_sim::pinball::physics::DRAG;
use skillbus_sim::pinball::{GOAL_REWARD, Pinball, PinballConfig, PinballOptions, Rules};
use skillbus_wire::msg::{Action, Transition};
use skillbus_wire::{Env, EnvError};

fn env(config: &str, rules: Rules) -> Pinball {
    Pinball::new(
        PinballConfig::builtin(config).unwrap(),
        PinballOptions {
            rules,
            ..Default::default()
        },
    )
}

fn step(p: &mut Pinball, a: u32) -> Transition {
    p.step(&Action::Discrete(a)).unwrap()
}

#[test]
fn hand_placed_ball_reaches_the_goal() {
    for rules in [Rules::Java, Rules::Rlpy] {
        let mut p = env("simple", rules);
        // 0.05 above the target centre (radius 0.04), falling.
        let obs = p.reset_to([0.9, 0.25, 0.0, -1.0]);
        let tr = step(&mut p, 4);
        assert_eq!(
            (tr.reward, tr.terminal, tr.truncated),
            (GOAL_REWARD, true, false)
        );
        assert_eq!(tr.episode, obs.episode);
        let [x, y, _, ydot] = [
            tr.next_state[0],
            tr.next_state[1],
            tr.next_state[2],
            tr.next_state[3],
        ];
        assert!(((x - 0.9).powi(2) + (y - 0.2).powi(2)).sqrt() < 0.04);
        assert_eq!(ydot, -1.0, "no drag on the goal step");
        match p.step(&Action::Discrete(0)) {
            Err(EnvError::EpisodeOver { episode, t }) => assert_eq!((episode, t), (obs.episode, 1)),
            other => panic!("expected EpisodeOver, got {other:?}"),
        }
        // A reset starts over.
        p.reset(None).unwrap();
        assert_eq!(step(&mut p, 4).reward, -1.0);
    }
}

/// Just above the top edge (0.368, 0.254)–(0.7, 0.2) of the polygon that `pinball_medium.cfg`
/// lists twice, moving down onto it.
const ABOVE_DUPLICATE: [f64; 4] = [0.538, 0.2517, 0.0, -0.6];

#[test]
fn hit_on_two_identical_polygons_reverses_the_velocity() {
    let mut p = env("medium", Rules::Rlpy);
    let medium = p.config().clone();
    assert_eq!(
        medium.polygons()[5],
        medium.polygons()[8],
        "the duplicate is polygons 5 and 8"
    );
    p.reset_to(ABOVE_DUPLICATE);
    let tr = step(&mut p, 4);
    // Two polygons hit in one substep: v' = −v, then drag.
    assert_eq!(tr.next_state[2], 0.0);
    assert_eq!(tr.next_state[3], 0.6 * DRAG);

    // With the duplicate removed the same hit is a reflection about the edge instead.
    let text: String = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/data/pinball/pinball_medium.cfg"
    ))
    .unwrap()
    .lines()
    .enumerate()
    .filter(|(i, _)| *i != 13) // line 14: the second copy
    .map(|(_, l)| format!("{l}\n"))
    .collect();
    let single = PinballConfig::parse(&text, "medium-deduplicated").unwrap();
    assert_eq!(single.polygons().len(), medium.polygons().len() - 1);
    let mut q = Pinball::new(
        single,
        PinballOptions {
            rules: Rules::Rlpy,
            ..Default::default()
        },
    );
    q.reset_to(ABOVE_DUPLICATE);
    let tr = step(&mut q, 4);
    let (xdot, ydot) = (tr.next_state[2], tr.next_state[3]);
    assert!(
        xdot > 0.05 && ydot > 0.0,
        "reflected off a sloped edge: {xdot} {ydot}"
    );
    assert!(
        ((xdot * xdot + ydot * ydot).sqrt() - 0.6 * DRAG).abs() < 1e-12,
        "speed kept"
    );
}

#[test]
fn leaving_the_square_per_rule_set() {
    // A table without walls, so the ball can leave the unit square.
    let open =
        PinballConfig::parse("ball 0.02\ntarget 0.5 0.5 0.01\nstart 0.9 0.9\n", "open").unwrap();
    for rules in [Rules::Java, Rules::Rlpy] {
        let mut p = Pinball::new(
            open.clone(),
            PinballOptions {
                rules,
                ..Default::default()
            },
        );
        p.reset_to([0.9995, 0.5, 0.9, 0.0]);
        let tr = step(&mut p, 0);
        assert_eq!(tr.next_state[0], 0.95);
        match rules {
            Rules::Java => assert_eq!(&tr.next_state[2..], &[0.0, 0.0]),
            Rules::Rlpy => assert_eq!(&tr.next_state[2..], &[(0.9 + 0.2) * DRAG, 0.0]),
        }
        p.reset_to([0.3, 0.0001, 0.0, -0.5]);
        let tr = step(&mut p, 3);
        assert_eq!(tr.next_state[1], 0.05);
        assert_eq!(tr.next_state[3] == 0.0, rules == Rules::Java);
    }
}

fn run(p: &mut Pinball, seed: u64, steps: usize) -> Vec<Transition> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out = Vec::with_capacity(steps);
    p.reset(Some(seed)).unwrap();
    for _ in 0..steps {
        let tr = step(p, rng.random_range(0..5));
        let done = tr.done();
        out.push(tr);
        if done {
            p.reset(None).unwrap();
        }
    }
    out
}

#[test]
fn same_seed_same_trajectory() {
    for config in ["hard", "medium"] {
        for rules in [Rules::Java, Rules::Rlpy] {
            let opts = PinballOptions {
                rules,
                seed: 9,
                max_steps: Some(500),
            };
            let mut a = Pinball::new(PinballConfig::builtin(config).unwrap(), opts);
            let mut b = Pinball::new(PinballConfig::builtin(config).unwrap(), opts);
            let (ta, tb) = (run(&mut a, 5, 3000), run(&mut b, 5, 3000));
            assert_eq!(ta, tb);
            assert!(
                ta.iter()
                    .all(|t| t.next_state.iter().all(|v| v.is_finite()))
            );
            let c = run(&mut a, 6, 3000);
            assert_ne!(ta, c, "a different action seed gives a different run");
        }
    }
}

#[test]
fn java_start_is_random_rlpy_start_is_first() {
    let text = "ball 0.02\ntarget 0.9 0.2 0.04\nstart 0.2 0.9 0.5 0.5 0.1 0.1\n";
    let config = PinballConfig::parse(text, "three-starts").unwrap();
    let starts = |rules: Rules, seeded: bool| {
        let mut p = Pinball::new(
            config.clone(),
            PinballOptions {
                rules,
                seed: 3,
                max_steps: None,
            },
        );
        let mut seen = std::collections::BTreeSet::new();
        for s in 0..64 {
            let obs = p.reset(seeded.then_some(s)).unwrap();
            assert_eq!(&obs.state[2..], &[0.0, 0.0]);
            seen.insert([obs.state[0].to_bits(), obs.state[1].to_bits()]);
        }
        seen.len()
    };
    assert_eq!(
        starts(Rules::Java, true),
        3,
        "seed variety covers every start"
    );
    assert_eq!(starts(Rules::Java, false), 3);
    assert_eq!(starts(Rules::Rlpy, true), 1);
    assert_eq!(starts(Rules::Rlpy, false), 1);
    // A seeded reset is a function of the seed alone.
    let mut p = Pinball::new(config.clone(), PinballOptions::default());
    let mut q = Pinball::new(
        config,
        PinballOptions {
            seed: 77,
            ..Default::default()
        },
    );
    q.reset(None).unwrap();
    for s in 0..16 {
        assert_eq!(
            p.reset(Some(s)).unwrap().state,
            q.reset(Some(s)).unwrap().state
        );
    }
}

#[test]
fn step_cap_truncates() {
    let mut p = Pinball::new(
        PinballConfig::builtin("simple").unwrap(),
        PinballOptions {
            max_steps: Some(5),
            ..Default::default()
        },
    );
    p.reset(None).unwrap();
    for t in 0..5 {
        let tr = step(&mut p, 1);
        assert_eq!(tr.t, t);
        assert!(!tr.terminal);
        assert_eq!(tr.truncated, t == 4);
    }
    assert!(matches!(
        p.step(&Action::Discrete(1)),
        Err(EnvError::EpisodeOver { episode: 0, t: 5 })
    ));
    assert_eq!(p.reset(None).unwrap().episode, 1);
    assert!(!step(&mut p, 1).done());
}
