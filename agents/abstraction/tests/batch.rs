//! Fig. 4.2's incremental statistics against the direct batch computation (explicit returns,
//! ρ̄ weights and design matrix, solved with nalgebra): w, the error sum and BIC agree to
//! 1e-9; trajectories add up as §4.1.2 says; the order of samples matters exactly as the
//! recursions say.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod support;

use skillbus_abstraction::{
    Sample, SampleCount, Selector, SelectorConfig, Statistics, TrajectoryStats, fit,
};
use skillbus_learn::FourierBasis;
use skillbus_wire::msg::{Action, FourierKind, StateFeature, Transition};
use support::{FeatTraj, abstraction, batch, close, returns, rho_bar, spec, trajectory};

fn incremental(trajs: &[FeatTraj], gamma: f64) -> Statistics {
    let q = trajs[0].phi[0].len();
    let mut s = Statistics::new(q);
    for t in trajs {
        let mut ts = TrajectoryStats::new(q, gamma);
        for ((phi, &r), &rho) in t.phi.iter().zip(&t.rewards).zip(&t.rho) {
            ts.push(phi, r, rho);
        }
        s.add_trajectory(&ts);
    }
    s
}

fn assert_matches_batch(trajs: &[FeatTraj], gamma: f64, eta: f64) {
    let s = incremental(trajs, gamma);
    let want = batch(trajs, gamma, eta);
    let a = s.a();
    for i in 0..a.nrows() {
        for j in 0..a.ncols() {
            assert!(close(a[(i, j)], want.a[(i, j)], 1e-12), "A[{i},{j}]");
        }
        assert!(close(s.b()[i], want.b[i], 1e-12), "b[{i}]");
    }
    assert!(
        close(s.rc(), want.rc, 1e-12),
        "R_c {} vs {}",
        s.rc(),
        want.rc
    );
    assert!(close(s.log_rho_bar(), want.log_rho_bar, 1e-12));
    let f = fit(&s, eta, SampleCount::Samples, "t").unwrap();
    assert!(!f.floored);
    for (got, w) in f.weights.iter().zip(want.w.iter()) {
        assert!(close(*got, *w, 1e-9), "w {got} vs {w}");
    }
    assert!(close(f.error, want.e, 1e-9), "e {} vs {}", f.error, want.e);
    assert!(
        close(f.bic, want.bic, 1e-9),
        "BIC {} vs {}",
        f.bic,
        want.bic
    );
    assert_eq!(f.samples as usize, want.m);
}

fn three_steps() -> FeatTraj {
    FeatTraj {
        phi: vec![vec![1.0, 0.5], vec![1.0, -0.25], vec![1.0, 1.0]],
        rewards: vec![1.0, -2.0, 3.0],
        rho: vec![0.9, 0.8, 0.95],
    }
}

#[test]
fn three_step_trajectory_by_hand() {
    let t = three_steps();
    // γ = 0.9: R₃ = 3, R₂ = −2 + 0.9·3 = 0.7, R₁ = 1 + 0.9·0.7 = 1.63;
    // ρ̄ = (0.9·0.8·0.95, 0.8·0.95, 0.95) = (0.684, 0.76, 0.95).
    let r = returns(&t.rewards, 0.9);
    assert!(close(r[0], 1.63, 1e-15) && close(r[1], 0.7, 1e-15) && r[2] == 3.0);
    let w = rho_bar(&t.rho);
    assert!(close(w[0], 0.684, 1e-15) && close(w[1], 0.76, 1e-15) && w[2] == 0.95);
    let s = incremental(std::slice::from_ref(&t), 0.9);
    let rc = 0.684 * 1.63f64.powi(2) + 0.76 * 0.49 + 0.95 * 9.0;
    assert!(close(s.rc(), rc, 1e-14));
    let b0 = 0.684 * 1.63 + 0.76 * 0.7 + 0.95 * 3.0;
    assert!(close(s.b()[0], b0, 1e-14));
    for eta in [0.0, 1e-4, 0.5] {
        assert_matches_batch(std::slice::from_ref(&t), 0.9, eta);
    }
}

#[test]
fn one_feature_and_gamma_one() {
    let t = FeatTraj {
        phi: vec![vec![0.3], vec![-0.7], vec![0.9]],
        rewards: vec![-1.0, -1.0, 10.0],
        rho: vec![0.95; 3],
    };
    assert_matches_batch(&[t], 1.0, 1e-4);
}

#[test]
fn two_trajectories_are_the_sum_of_each() {
    let t1 = three_steps();
    let t2 = FeatTraj {
        phi: vec![vec![1.0, -1.0], vec![1.0, 0.0]],
        rewards: vec![0.5, 2.0],
        rho: vec![0.7, 1.0],
    };
    let both = incremental(&[t1.clone(), t2.clone()], 0.9);
    let mut sum = incremental(std::slice::from_ref(&t1), 0.9);
    assert!(sum.merge(&incremental(std::slice::from_ref(&t2), 0.9)));
    assert_eq!(both, sum);
    assert_eq!((both.samples(), both.trajectories()), (5, 2));
    assert_matches_batch(&[t1.clone(), t2.clone()], 0.9, 1e-4);
    // Running them as one long trajectory is a different model (returns and ρ̄ cross over).
    let joined = FeatTraj {
        phi: [t1.phi.clone(), t2.phi.clone()].concat(),
        rewards: [t1.rewards.clone(), t2.rewards.clone()].concat(),
        rho: [t1.rho.clone(), t2.rho.clone()].concat(),
    };
    let one = incremental(&[joined], 0.9);
    assert!((one.rc() - both.rc()).abs() > 1e-3);
}

#[test]
fn sample_order_matters_exactly_as_the_recursions_say() {
    let t = three_steps();
    let rev = FeatTraj {
        phi: t.phi.iter().rev().cloned().collect(),
        rewards: t.rewards.iter().rev().copied().collect(),
        rho: t.rho.iter().rev().copied().collect(),
    };
    // The reversed trajectory matches its own batch answer ...
    assert_matches_batch(std::slice::from_ref(&rev), 0.9, 1e-4);
    // ... and is a different data set: later samples have less future, more weight.
    let (a, b) = (incremental(&[t], 0.9), incremental(&[rev], 0.9));
    assert!((a.rc() - b.rc()).abs() > 1e-3);
    assert!((a.b()[0] - b.b()[0]).abs() > 1e-3);
}

fn selector() -> Selector {
    let lib = vec![abstraction(
        "x0",
        vec![StateFeature::Var(0)],
        spec(1, FourierKind::Full),
    )];
    Selector::new(&lib, 2, 3, SelectorConfig::default()).unwrap()
}

#[test]
fn selector_uses_the_abstractions_fourier_features() {
    let states = vec![
        vec![0.1, 9.0],
        vec![0.4, -3.0],
        vec![0.8, 0.0],
        vec![1.0, 1.0],
    ];
    let rewards = vec![-1.0, -1.0, 5.0];
    let mut sel = selector();
    sel.observe_trajectory(&trajectory("t", states.clone(), rewards.clone()))
        .unwrap();
    let basis = FourierBasis::new(spec(1, FourierKind::Full), vec![(0.0, 1.0)]).unwrap();
    let ft = FeatTraj {
        phi: states[..3].iter().map(|s| basis.eval(&s[..1])).collect(),
        rewards: rewards.clone(),
        rho: vec![0.95; 3],
    };
    let want = batch(&[ft], 1.0, 1e-4);
    let f = sel.fit("x0").unwrap();
    for (g, w) in f.weights.iter().zip(want.w.iter()) {
        assert!(close(*g, *w, 1e-9));
    }
    let want_bic = want.bic_with(sel.config().sample_count);
    assert!(close(f.bic, want_bic, 1e-9) && close(f.error, want.e, 1e-9));
    let iv = sel.initial_value("x0").unwrap();
    assert_eq!(iv.weights, f.weights);
    assert_eq!(iv.fourier, spec(1, FourierKind::Full));

    // The same data as samples and as bus transitions gives the same statistics, bit for bit.
    let mut by_sample = selector();
    for k in 0..3 {
        let mut s = Sample::new(&states[k], rewards[k]);
        s.end = k == 2;
        by_sample.observe(&s).unwrap();
    }
    let mut by_transition = selector();
    for k in 0..3 {
        by_transition
            .observe_transition(&Transition {
                episode: 0,
                t: k as u64,
                state: states[k].clone(),
                action: Action::Discrete(1),
                reward: rewards[k],
                next_state: states[k + 1].clone(),
                terminal: k == 2,
                truncated: false,
            })
            .unwrap();
    }
    let s0 = sel.statistics("x0").unwrap();
    assert_eq!(s0, by_sample.statistics("x0").unwrap());
    assert_eq!(s0, by_transition.statistics("x0").unwrap());
}

#[test]
fn per_sample_rho_is_honoured() {
    let states = [[0.2, 0.0], [0.6, 0.0], [0.9, 0.0]];
    let rewards = [1.0, 0.0, 2.0];
    let rho = [0.5, 0.99, 0.8];
    let mut sel = selector();
    for k in 0..3 {
        let mut s = Sample::new(&states[k], rewards[k]).with_rho(rho[k]);
        s.end = k == 2;
        sel.observe(&s).unwrap();
    }
    let basis = FourierBasis::new(spec(1, FourierKind::Full), vec![(0.0, 1.0)]).unwrap();
    let ft = FeatTraj {
        phi: states.iter().map(|s| basis.eval(&s[..1])).collect(),
        rewards: rewards.to_vec(),
        rho: rho.to_vec(),
    };
    let want = batch(&[ft], 1.0, 1e-4);
    let f = sel.fit("x0").unwrap();
    assert!(close(f.bic, want.bic_with(sel.config().sample_count), 1e-9));
    assert!(close(
        sel.statistics("x0").unwrap().log_rho_bar(),
        want.log_rho_bar,
        1e-12
    ));
}
