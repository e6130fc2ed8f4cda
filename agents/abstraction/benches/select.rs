//! Abstraction-selection benches on a synthetic library shaped like the Continuous Playroom's
//! (seed §4.2.1): 15 effector–object abstractions of two difference features, one random
//! abstraction of two features, and a null abstraction over 120 task features. At the
//! learning order (10th: 121 features per pair, 1320 for the independent null basis) and at
//! the seed's selection order (2nd, §4.3: 9 and 360). Times one sample into all 17
//! abstractions (Fig. 4.2 lines 8–14), each kind alone, and a full ranking + selection
//! (lines 15–21 for all 17, the posterior and the initial value). The `playroom` group does
//! the same with the real library of `skillbus_sim::playroom` (gated task features, 20-variable
//! states from optimal sample trajectories) at the seed's selection order 2.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use skillbus_abstraction::{Sample, Selector, SelectorConfig};
use skillbus_sim::playroom::{
    NUM_ACTIONS, OptionTarget, STATE_DIM as PLAYROOM_DIM, SamplePolicy, abstraction_library,
    option_trajectory,
};
use skillbus_wire::msg::{Abstraction, FourierKind, FourierSpec, StateFeature};

/// 3 effectors × 2 + 6 objects × 2 raw positions, then 120 task features.
const RAW: u32 = 18;
const STATE_DIM: usize = RAW as usize + 120;

fn library(order: u32) -> Vec<Abstraction> {
    let full = FourierSpec {
        order,
        kind: FourierKind::Full,
    };
    let mut lib = Vec::new();
    for e in 0..3u32 {
        for o in 0..5u32 {
            let (ex, ox) = (2 * e, 6 + 2 * o);
            lib.push(Abstraction {
                name: format!("e{e}o{o}"),
                features: vec![
                    StateFeature::Diff(ox, ex),
                    StateFeature::Diff(ox + 1, ex + 1),
                ],
                bounds: vec![(-1.0, 1.0); 2],
                actions: None,
                fourier: full,
            });
        }
    }
    lib.push(Abstraction {
        name: "random".into(),
        features: vec![StateFeature::Random; 2],
        bounds: vec![(0.0, 1.0); 2],
        actions: None,
        fourier: full,
    });
    lib.push(Abstraction {
        name: "null".into(),
        features: (RAW..RAW + 120).map(StateFeature::Var).collect(),
        bounds: vec![(-1.0, 1.0); 120],
        actions: None,
        fourier: FourierSpec {
            order,
            kind: FourierKind::Independent,
        },
    });
    lib
}

fn states(n: usize) -> Vec<Vec<f64>> {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    (0..n)
        .map(|_| {
            let mut s: Vec<f64> = (0..RAW).map(|_| rng.random::<f64>()).collect();
            s.extend((0..120).map(|_| rng.random_range(-1.0..1.0)));
            s
        })
        .collect()
}

fn selector(lib: &[Abstraction]) -> Selector {
    Selector::new(lib, STATE_DIM, 13, SelectorConfig::default()).unwrap()
}

fn update(c: &mut Criterion) {
    let xs = states(1024);
    let mut g = c.benchmark_group("update_per_sample");
    g.measurement_time(Duration::from_secs(3));
    for order in [10, 2] {
        let lib = library(order);
        let cases: [(&str, Vec<Abstraction>); 3] = [
            ("all17", lib.clone()),
            ("one_pair", vec![lib[0].clone()]),
            ("null", vec![lib[16].clone()]),
        ];
        for (label, l) in cases {
            let mut sel = selector(&l);
            let q: usize = l
                .iter()
                .map(|a| a.fourier.num_features(a.features.len()).unwrap())
                .sum();
            let mut i = 0usize;
            g.bench_function(format!("order{order}/{label}_{q}features"), |b| {
                b.iter(|| {
                    i = (i + 1) & 1023;
                    sel.observe(black_box(&Sample::new(&xs[i], -1.0))).unwrap();
                });
            });
        }
    }
    g.finish();
}

fn select(c: &mut Criterion) {
    let xs = states(1024);
    let mut g = c.benchmark_group("select");
    g.sample_size(10).measurement_time(Duration::from_secs(5));
    for order in [10, 2] {
        let mut sel = selector(&library(order));
        // 5 trajectories of 60 steps (seed §4.2.2 commits after 5 episodes).
        for t in 0..5 {
            for k in 0..60 {
                let mut s = Sample::new(
                    &xs[(t * 60 + k) & 1023],
                    if k == 59 { 1000.0 } else { -1.0 },
                );
                s.end = k == 59;
                sel.observe(&s).unwrap();
            }
        }
        g.bench_function(format!("order{order}/all17_rank_and_select"), |b| {
            b.iter(|| black_box(sel.select().unwrap()));
        });
    }
    g.finish();
}

/// The real Playroom library at selection order 2: one sample into all 17 abstractions, and
/// rank + select after 5 optimal trajectories of one target (seed §4.2.2 commits after 5).
fn playroom(c: &mut Criterion) {
    let lib = abstraction_library();
    let config = SelectorConfig {
        selection_order: Some(2),
        ..SelectorConfig::default()
    };
    let new = || Selector::new(&lib, PLAYROOM_DIM, NUM_ACTIONS, config).unwrap();
    let target = OptionTarget::all()[12]; // hand-bell
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let trajectories: Vec<_> = (0..20)
        .map(|_| option_trajectory(&mut rng, target, SamplePolicy::Optimal, 500))
        .collect();
    let states: Vec<&[f64]> = trajectories
        .iter()
        .flat_map(|t| t.states.iter().map(Vec::as_slice))
        .collect();
    let mut g = c.benchmark_group("playroom");
    g.measurement_time(Duration::from_secs(3));
    let mut sel = new();
    let mut i = 0usize;
    g.bench_function("order2/update_per_sample_all17", |b| {
        b.iter(|| {
            i = (i + 1) % states.len();
            sel.observe(black_box(&Sample::new(states[i], -1.0)))
                .unwrap();
        });
    });
    let mut sel = new();
    for t in &trajectories[..5] {
        sel.observe_trajectory(t).unwrap();
    }
    g.sample_size(20);
    g.bench_function("order2/rank_and_select_all17_5traj", |b| {
        b.iter(|| black_box(sel.select().unwrap()));
    });
    g.finish();
}

criterion_group!(benches, update, select, playroom);
criterion_main!(benches);
