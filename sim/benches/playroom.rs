//! Continuous Playroom speed: steps per second with seeded random actions through the `Env`
//! trait, and the 120 gated task features of the null abstraction through `AbstractionMap`.

use std::fmt::Debug;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use skillbus_learn::AbstractionMap;
use skillbus_sim::playroom::features::null_abstraction;
use skillbus_sim::playroom::{NUM_ACTIONS, Playroom, PlayroomOptions, STATE_DIM};
use skillbus_wire::Env;
use skillbus_wire::msg::Action;

/// Steps per iteration.
const BATCH: usize = 10_000;

fn ok<T, E: Debug>(r: Result<T, E>) -> T {
    match r {
        Ok(v) => v,
        Err(e) => panic!("{e:?}"),
    }
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("playroom");
    group.throughput(Throughput::Elements(BATCH as u64));
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let actions: Vec<Action> = (0..BATCH)
        .map(|_| Action::Discrete(rng.random_range(0..NUM_ACTIONS as u32)))
        .collect();
    let mut env = Playroom::new(PlayroomOptions {
        seed: 1,
        max_steps: Some(1000),
    });
    group.bench_function("env_step", |b| {
        b.iter(|| {
            ok(env.reset(Some(1)));
            for a in &actions {
                if ok(env.step(a)).done() {
                    ok(env.reset(None));
                }
            }
            env.state()
        });
    });
    let states: Vec<Vec<f64>> = {
        ok(env.reset(Some(2)));
        actions
            .iter()
            .map(|a| {
                if ok(env.step(a)).done() {
                    ok(env.reset(None));
                }
                env.state().to_vec()
            })
            .collect()
    };
    let null = ok(AbstractionMap::new(
        &null_abstraction(),
        STATE_DIM,
        NUM_ACTIONS,
    ));
    let mut out = vec![0.0; null.inputs()];
    group.bench_function("task_features_120", |b| {
        b.iter(|| {
            for s in &states {
                ok(null.map_into(s, &mut out, &mut rng));
            }
            out[0]
        });
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
