//! A selection problem with a known answer: four independent state variables, the return a
//! function of x2 alone. The abstraction over x2 must win with posterior ≈ 1 after a few
//! trajectories; the random abstraction, the other variables and the bigger abstractions lose.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod support;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use skillbus_abstraction::{Commitment, Decision, DecisionRule, Prior, Selector, SelectorConfig};
use skillbus_learn::FourierBasis;
use skillbus_wire::msg::{Abstraction, FourierKind, StateFeature, Trajectory};
use support::{abstraction, spec, trajectory};

fn library() -> Vec<Abstraction> {
    let full2 = spec(2, FourierKind::Full);
    let mut lib: Vec<Abstraction> = (0..4)
        .map(|i| abstraction(&format!("x{i}"), vec![StateFeature::Var(i)], full2))
        .collect();
    lib.push(abstraction("random", vec![StateFeature::Random], full2));
    lib.push(abstraction(
        "x0x1",
        vec![StateFeature::Var(0), StateFeature::Var(1)],
        full2,
    ));
    lib.push(abstraction(
        "all",
        (0..4).map(StateFeature::Var).collect(),
        spec(2, FourierKind::Independent),
    ));
    lib
}

/// x2 starts in [0.3, 1] and drops by 0.05 per step; the episode ends when it reaches 0
/// (reward +10), every other step costs −1. x0, x1, x3 are fresh uniform draws each step.
/// The return from a state is 11 − ceil(x2 / 0.05).
fn episode(rng: &mut ChaCha8Rng, id: usize) -> Trajectory {
    let mut x2: f64 = rng.random_range(0.3..1.0);
    let mut states = Vec::new();
    let mut rewards = Vec::new();
    loop {
        states.push(vec![rng.random(), rng.random(), x2, rng.random()]);
        x2 -= 0.05;
        if x2 <= 1e-9 {
            rewards.push(10.0);
            states.push(vec![rng.random(), rng.random(), 0.0, rng.random()]);
            break;
        }
        rewards.push(-1.0);
    }
    trajectory(&format!("e{id}"), states, rewards)
}

#[test]
fn the_relevant_variable_wins_and_random_loses() {
    let mut rng = ChaCha8Rng::seed_from_u64(42);
    let mut sel = Selector::new(&library(), 4, 1, SelectorConfig::default()).unwrap();
    let x2 = sel.index("x2").unwrap();
    let mut commitment = Commitment::new(DecisionRule::default()).unwrap();
    let mut decisions = Vec::new();
    for i in 0..8 {
        sel.observe_trajectory(&episode(&mut rng, i)).unwrap();
        let r = sel.rank().unwrap();
        let p = r.posterior();
        assert!((p.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        if i >= 2 {
            assert_eq!(r.best(), x2, "after {} trajectories: {p:?}", i + 1);
            assert!(p[x2] > 0.99, "after {} trajectories: {p:?}", i + 1);
            assert!(r.get("random").unwrap().posterior < 1e-6);
        }
        assert_eq!(r.order()[0], r.best());
        decisions.push(commitment.update(&r));
    }
    // Seed §4.2.2: commit at the 5th episode (confident well before), then keep.
    assert_eq!(decisions[..4], [Decision::Wait; 4]);
    assert_eq!(decisions[4], Decision::Commit(x2));
    assert!(decisions[5..].iter().all(|d| *d == Decision::Keep(x2)));

    let s = sel.select().unwrap();
    assert_eq!(s.name(), "x2");
    assert!(s.confidence > 0.99);
    // The initial value approximates V(x2) = 11 − ceil(x2 / 0.05) (order 2: a smooth fit).
    let basis = FourierBasis::new(s.initial.fourier, vec![(0.0, 1.0)]).unwrap();
    for x in [0.5, 0.9] {
        let v: f64 = basis
            .eval(&[x])
            .iter()
            .zip(&s.initial.weights)
            .map(|(p, w)| p * w)
            .sum();
        let want = 11.0 - (x / 0.05f64).ceil();
        assert!((v - want).abs() < 1.5, "V({x}) = {v}, want ≈ {want}");
    }
    // BIC favours the smaller abstraction that fits as well: `all` contains x2 too.
    let r = &s.ranking;
    assert!(r.get("x2").unwrap().bic() > r.get("all").unwrap().bic());
    assert!(r.get("all").unwrap().bic() > r.get("x0").unwrap().bic());
}

#[test]
fn a_zero_prior_rules_an_abstraction_out() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut w = vec![1.0; 7];
    w[2] = 0.0;
    let mut sel = Selector::new(&library(), 4, 1, SelectorConfig::default())
        .unwrap()
        .with_prior(Prior::Weights(w))
        .unwrap();
    for i in 0..4 {
        sel.observe_trajectory(&episode(&mut rng, i)).unwrap();
    }
    let r = sel.rank().unwrap();
    assert_eq!(r.get("x2").unwrap().posterior, 0.0);
    // The only other abstraction that sees x2 takes over.
    assert_eq!(r.best_entry().name, "all");
}

#[test]
fn a_lower_selection_order_and_the_upgrade_to_the_learning_order() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let mut lib = library();
    for a in &mut lib {
        a.fourier.order = 5;
    }
    let config = SelectorConfig {
        selection_order: Some(2),
        ..SelectorConfig::default()
    };
    let mut sel = Selector::new(&lib, 4, 1, config).unwrap();
    for i in 0..4 {
        sel.observe_trajectory(&episode(&mut rng, i)).unwrap();
    }
    let s = sel.select().unwrap();
    assert_eq!(s.name(), "x2");
    assert_eq!(s.initial.weights.len(), 3);
    let learn = s.initial.upgrade(lib[2].fourier).unwrap();
    assert_eq!(learn.weights.len(), 6);
    assert_eq!(&learn.weights[..3], &s.initial.weights[..]);
    assert!(learn.weights[3..].iter().all(|w| *w == 0.0));
    // An option with τ of 4 actions starts with Q(s, a) = V(s) for each.
    let policy = learn.to_policy(4);
    assert_eq!(policy.weights.len(), 4);
    assert_eq!(policy.fourier, lib[2].fourier);
}
