//! Pinball steps per second with seeded random actions, on the simple and hard tables:
//! through the `Env` trait (what agents call) and the bare physics step.

use std::fmt::Debug;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use skillbus_sim::pinball::physics::{self, Ball};
use skillbus_sim::pinball::{Pinball, PinballConfig, PinballOptions, Rules, Table, Thrust};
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

fn actions(seed: u64) -> Vec<u32> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..BATCH).map(|_| rng.random_range(0..5)).collect()
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("pinball");
    group.throughput(Throughput::Elements(BATCH as u64));
    let acts = actions(1);
    for name in ["simple", "hard"] {
        let config = ok(PinballConfig::builtin(name));
        for rules in [Rules::Java, Rules::Rlpy] {
            let options = PinballOptions {
                rules,
                seed: 1,
                max_steps: Some(1000),
            };
            let mut env = Pinball::new(config.clone(), options);
            group.bench_function(format!("env_step/{name}/{rules:?}"), |b| {
                b.iter(|| {
                    ok(env.reset(Some(1)));
                    for &a in &acts {
                        if ok(env.step(&Action::Discrete(a))).done() {
                            ok(env.reset(None));
                        }
                    }
                    env.state()
                });
            });
        }
        let table = Table::new(&config);
        let [x, y] = config.starts()[0];
        let thrusts: Vec<Thrust> = acts.iter().filter_map(|&a| Thrust::from_index(a)).collect();
        group.bench_function(format!("physics_step/{name}/Java"), |b| {
            b.iter(|| {
                let mut ball = Ball {
                    x,
                    y,
                    xdot: 0.0,
                    ydot: 0.0,
                };
                for (i, &a) in thrusts.iter().enumerate() {
                    if physics::step(&table, Rules::Java, &mut ball, a) || i % 1000 == 999 {
                        ball = Ball {
                            x,
                            y,
                            xdot: 0.0,
                            ydot: 0.0,
                        };
                    }
                }
                ball
            });
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
