//! The sample size of the likelihood and the BIC penalty on Continuous Playroom trajectories of
//! a random policy (seed Fig. 4.5b): the over-parameterised abstraction of all 30 differences
//! (90 basis functions at order 2, the null abstraction's kind) against the target's pair and a
//! correlated wrong pair (9 each). Counting every sample (n = m, Fig. 4.2 as printed) it wins,
//! with certainty, although ρ = 0.95 leaves only the last ≈ 20 samples of each ~1000-step
//! trajectory any weight; with an effective sample size of the weights it loses to the pair.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use skillbus_abstraction::{SampleCount, Selector, SelectorConfig};
use skillbus_sim::playroom::features::{differences_abstraction, pair_abstraction};
use skillbus_sim::playroom::{
    NUM_ACTIONS, OptionTarget, STATE_DIM, SamplePolicy, option_trajectory,
};
use skillbus_wire::msg::Trajectory;

fn target(name: &str) -> OptionTarget {
    OptionTarget::all()
        .into_iter()
        .find(|t| t.name() == name)
        .unwrap()
}

fn random_trajectories(n: usize) -> Vec<Trajectory> {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    (0..n)
        .map(|_| option_trajectory(&mut rng, target("hand-ball"), SamplePolicy::Random, 3000))
        .collect()
}

fn choice(trajectories: &[Trajectory], count: SampleCount) -> (String, f64, f64) {
    let library = vec![
        pair_abstraction(target("hand-ball")),
        pair_abstraction(target("hand-bell")),
        differences_abstraction(),
    ];
    let config = SelectorConfig {
        rho: 0.95,
        selection_order: Some(2),
        sample_count: count,
        ..SelectorConfig::default()
    };
    let mut s = Selector::new(&library, STATE_DIM, NUM_ACTIONS, config).unwrap();
    for t in trajectories {
        s.observe_trajectory(t).unwrap();
    }
    let sel = s.select().unwrap();
    let n = sel.ranking.entries[0]
        .fit
        .as_ref()
        .unwrap()
        .effective_samples;
    (sel.name().to_owned(), sel.confidence, n)
}

#[test]
fn counting_every_sample_lets_the_big_abstraction_win_and_effective_counts_do_not() {
    let trajectories = random_trajectories(6);
    let m: usize = trajectories.iter().map(|t| t.rewards.len()).sum();
    let (literal, confidence, n) = choice(&trajectories, SampleCount::Samples);
    assert_eq!(n, m as f64);
    assert_eq!(literal, "differences", "m = {m}");
    assert!(confidence > 0.99, "{confidence}");
    for count in [SampleCount::WeightSum, SampleCount::Kish] {
        let (chosen, _, n) = choice(&trajectories, count);
        assert_eq!(chosen, "hand-ball", "{count}: n = {n}, m = {m}");
        // ≈ 19 (Σρ̄) or ≈ 39 (Kish) per trajectory at ρ = 0.95, far below m.
        assert!(n < 50.0 * trajectories.len() as f64, "{count}: n = {n}");
    }
}
