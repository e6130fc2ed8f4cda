//! Hot-path benches: one Sarsa(λ) step with a 4th-order full Fourier basis over 4 variables and
//! 5 actions (features, Q for all actions, trace and weight updates over 3125 weights), the raw
//! arithmetic floor (a dot product and an axpy over 3125 f64), and Fourier features fast
//! (angle addition) vs direct (one cos per feature).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use skillbus_learn::kernels::{axpy, dot};
use skillbus_learn::{Agent, FourierBasis, TdConfig};
use skillbus_wire::msg::{FourierKind, FourierSpec};

const BOUNDS: [(f64, f64); 4] = [(0.0, 1.0), (0.0, 1.0), (-1.0, 1.0), (-1.0, 1.0)];

fn states(n: usize) -> Vec<[f64; 4]> {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    (0..n)
        .map(|_| {
            [
                rng.random::<f64>(),
                rng.random::<f64>(),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            ]
        })
        .collect()
}

fn basis(order: u32) -> FourierBasis {
    FourierBasis::new(
        FourierSpec {
            order,
            kind: FourierKind::Full,
        },
        BOUNDS.to_vec(),
    )
    .unwrap()
}

fn sarsa_step(c: &mut Criterion) {
    let xs = states(4096);
    let mut g = c.benchmark_group("sarsa_step");
    for lambda in [0.9, 0.0] {
        let cfg = TdConfig::sarsa(0.001, 1.0, lambda, 0.01);
        let mut agent = Agent::new(basis(4), 5, cfg, 7).unwrap();
        agent.begin(&xs[0]).unwrap();
        // Warm the traces of every action so λ > 0 updates all 3125 weights.
        for x in xs.iter().take(2000) {
            agent.step(-1.0, x, false).unwrap();
        }
        let mut i = 0usize;
        g.bench_function(
            format!("fourier4_full_4vars_5actions/lambda{lambda}"),
            |b| {
                b.iter(|| {
                    i = (i + 1) & 4095;
                    black_box(agent.step(-1.0, black_box(&xs[i]), false).unwrap())
                });
            },
        );
    }
    g.finish();
}

fn parts(c: &mut Criterion) {
    let xs = states(1024);
    let b4 = basis(4);
    let mut phi = vec![0.0; b4.len()];
    b4.eval_into(&xs[0], &mut phi, &mut Vec::new());
    let mut q = skillbus_learn::QFunction::new(b4.len(), 5);
    for (i, w) in q.as_mut_slice().iter_mut().enumerate() {
        *w = (i as f64).sin();
    }
    let mut out = vec![0.0; 5];
    c.bench_function("sarsa_parts/q_all_5_actions_625", |b| {
        b.iter(|| {
            q.values_into(black_box(&phi), &mut out);
            black_box(out[4])
        });
    });
}

fn floor(c: &mut Criterion) {
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let n = 3125;
    let x: Vec<f64> = (0..n).map(|_| rng.random::<f64>()).collect();
    let mut y: Vec<f64> = (0..n).map(|_| rng.random::<f64>()).collect();
    c.bench_function("floor/dot_plus_axpy_3125", |b| {
        b.iter(|| {
            let d = dot(black_box(&x), &y);
            axpy(black_box(1e-9), &x, &mut y);
            black_box(d)
        });
    });
}

fn fourier(c: &mut Criterion) {
    let xs = states(1024);
    let mut g = c.benchmark_group("fourier_625");
    let b4 = basis(4);
    let mut out = vec![0.0; b4.len()];
    let mut scratch = Vec::new();
    let mut i = 0usize;
    g.bench_function("fast", |b| {
        b.iter(|| {
            i = (i + 1) & 1023;
            b4.eval_into(black_box(&xs[i]), &mut out, &mut scratch);
            black_box(out[1])
        });
    });
    g.bench_function("direct", |b| {
        b.iter(|| {
            i = (i + 1) & 1023;
            b4.eval_direct_into(black_box(&xs[i]), &mut out);
            black_box(out[1])
        });
    });
    g.finish();

    let mut g = c.benchmark_group("fourier_independent_1320");
    let ind = FourierBasis::new(
        FourierSpec {
            order: 10,
            kind: FourierKind::Independent,
        },
        vec![(0.0, 1.0); 120],
    )
    .unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let ys: Vec<Vec<f64>> = (0..64)
        .map(|_| (0..120).map(|_| rng.random::<f64>()).collect())
        .collect();
    let mut out = vec![0.0; ind.len()];
    g.bench_function("fast", |b| {
        b.iter(|| {
            i = (i + 1) & 63;
            ind.eval_into(black_box(&ys[i]), &mut out, &mut scratch);
            black_box(out[1])
        });
    });
    g.bench_function("direct", |b| {
        b.iter(|| {
            i = (i + 1) & 63;
            ind.eval_direct_into(black_box(&ys[i]), &mut out);
            black_box(out[1])
        });
    });
    g.finish();
}

criterion_group!(benches, sarsa_step, parts, floor, fourier);
criterion_main!(benches);
