//! Invariants by proptest: Fig. 4.2's recursions equal the batch weighted regression for any
//! trajectories, ρ and γ (so the order of samples matters exactly as the batch model says);
//! the posterior sums to 1 and does not depend on the library's order.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod support;

use proptest::prelude::*;
use skillbus_abstraction::{
    SampleCount, Selector, SelectorConfig, Statistics, TrajectoryStats, fit,
};
use skillbus_wire::msg::{Abstraction, FourierKind, StateFeature, Trajectory};
use support::{FeatTraj, abstraction, batch, close, spec, trajectory};

fn feat_traj(q: usize) -> impl Strategy<Value = FeatTraj> {
    (1usize..9).prop_flat_map(move |n| {
        (
            prop::collection::vec(prop::collection::vec(-1.0f64..1.0, q), n),
            prop::collection::vec(-5.0f64..5.0, n),
            prop::collection::vec(0.5f64..=1.0, n),
        )
            .prop_map(|(phi, rewards, rho)| FeatTraj { phi, rewards, rho })
    })
}

fn pool() -> Vec<Abstraction> {
    vec![
        abstraction("v0", vec![StateFeature::Var(0)], spec(2, FourierKind::Full)),
        abstraction("v1", vec![StateFeature::Var(1)], spec(3, FourierKind::Full)),
        abstraction("v2", vec![StateFeature::Var(2)], spec(1, FourierKind::Full)),
        Abstraction {
            bounds: vec![(-1.0, 1.0)],
            ..abstraction(
                "d01",
                vec![StateFeature::Diff(0, 1)],
                spec(2, FourierKind::Full),
            )
        },
        abstraction(
            "rand",
            vec![StateFeature::Random],
            spec(2, FourierKind::Full),
        ),
        abstraction(
            "v0v2",
            vec![StateFeature::Var(0), StateFeature::Var(2)],
            spec(1, FourierKind::Full),
        ),
        abstraction(
            "null",
            (0..3).map(StateFeature::Var).collect(),
            spec(2, FourierKind::Independent),
        ),
    ]
}

fn bus_trajs() -> impl Strategy<Value = Vec<Trajectory>> {
    let one = (2usize..12).prop_flat_map(|n| {
        (
            prop::collection::vec(prop::collection::vec(0.0f64..1.0, 3), n + 1),
            prop::collection::vec(-2.0f64..2.0, n),
        )
    });
    prop::collection::vec(one, 1..4).prop_map(|ts| {
        ts.into_iter()
            .enumerate()
            .map(|(i, (s, r))| trajectory(&format!("t{i}"), s, r))
            .collect()
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    #[test]
    fn recursions_equal_the_batch_regression(
        (q, trajs) in (1usize..4).prop_flat_map(|q| (Just(q), prop::collection::vec(feat_traj(q), 1..4))),
        gamma in 0.0f64..=1.0,
        eta in 0.01f64..1.0,
    ) {
        let mut s = Statistics::new(q);
        for t in &trajs {
            let mut ts = TrajectoryStats::new(q, gamma);
            for ((phi, &r), &rho) in t.phi.iter().zip(&t.rewards).zip(&t.rho) {
                ts.push(phi, r, rho);
            }
            s.add_trajectory(&ts);
        }
        let want = batch(&trajs, gamma, eta);
        prop_assert!(close(s.rc(), want.rc, 1e-11));
        let f = fit(&s, eta, SampleCount::Samples, "p").unwrap();
        for (g, w) in f.weights.iter().zip(want.w.iter()) {
            prop_assert!(close(*g, *w, 1e-9), "w {} vs {}", g, w);
        }
        // The effective sizes: the recursions' sums equal the weights', 1 ≤ Kish ≤ m, Σρ̄ ≤ m.
        let m = s.samples() as f64;
        for count in SampleCount::ALL {
            prop_assert!(close(s.sample_size(count), want.sample_size(count), 1e-12), "{}", count);
            prop_assert!(s.sample_size(count) <= m * (1.0 + 1e-12), "{} > m", count);
        }
        prop_assert!(s.sample_size(SampleCount::Kish) >= 1.0 - 1e-12);
        // e is a difference of R_c-sized terms: compare where it is not lost to rounding.
        prop_assume!(want.e > 1e-6 * want.rc && !f.floored);
        prop_assert!(close(f.error, want.e, 1e-9), "e {} vs {}", f.error, want.e);
        prop_assert!(close(f.bic, want.bic, 1e-9), "bic {} vs {}", f.bic, want.bic);
        for count in SampleCount::ALL {
            let g = fit(&s, eta, count, "p").unwrap();
            prop_assert_eq!(&g.weights, &f.weights);
            prop_assert_eq!(g.error.to_bits(), f.error.to_bits());
            let want_bic = want.bic_with(count);
            prop_assert!(close(g.bic, want_bic, 1e-9), "{}: bic {} vs {}", count, g.bic, want_bic);
        }
    }

    #[test]
    fn with_rho_one_every_sample_count_is_m(
        (q, mut trajs) in (1usize..4).prop_flat_map(|q| (Just(q), prop::collection::vec(feat_traj(q), 1..4))),
        eta in 0.01f64..1.0,
    ) {
        let mut s = Statistics::new(q);
        for t in &mut trajs {
            t.rho.iter_mut().for_each(|r| *r = 1.0);
            let mut ts = TrajectoryStats::new(q, 1.0);
            for (phi, &r) in t.phi.iter().zip(&t.rewards) {
                ts.push(phi, r, 1.0);
            }
            s.add_trajectory(&ts);
        }
        let f = fit(&s, eta, SampleCount::Samples, "p").unwrap();
        for count in SampleCount::ALL {
            prop_assert_eq!(s.sample_size(count), s.samples() as f64);
            let g = fit(&s, eta, count, "p").unwrap();
            prop_assert_eq!(g.bic.to_bits(), f.bic.to_bits(), "{}", count);
            prop_assert_eq!(g.log_likelihood.to_bits(), f.log_likelihood.to_bits());
        }
    }

    #[test]
    fn posterior_sums_to_one_and_ignores_library_order(
        perm in Just((0..7).collect::<Vec<usize>>()).prop_shuffle(),
        trajs in bus_trajs(),
        rho in 0.8f64..=1.0,
        seed in any::<u64>(),
    ) {
        let config = SelectorConfig { rho, seed, ..SelectorConfig::default() };
        let lib = pool();
        let shuffled: Vec<Abstraction> = perm.iter().map(|&i| lib[i].clone()).collect();
        let mut a = Selector::new(&lib, 3, 2, config).unwrap();
        let mut b = Selector::new(&shuffled, 3, 2, config).unwrap();
        for t in &trajs {
            a.observe_trajectory(t).unwrap();
            b.observe_trajectory(t).unwrap();
        }
        let (ra, rb) = (a.rank().unwrap(), b.rank().unwrap());
        for r in [&ra, &rb] {
            let total: f64 = r.posterior().iter().sum();
            prop_assert!((total - 1.0).abs() < 1e-12, "sum {}", total);
            prop_assert!(r.entries.iter().all(|e| (0.0..=1.0).contains(&e.posterior)));
        }
        for e in &ra.entries {
            let other = rb.get(&e.name).unwrap();
            prop_assert_eq!(e.bic().to_bits(), other.bic().to_bits());
            prop_assert!((e.posterior - other.posterior).abs() < 1e-12);
        }
        prop_assert!((ra.confidence() - rb.confidence()).abs() < 1e-12);
    }
}
