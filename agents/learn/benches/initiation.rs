//! Retraining a converged initiation set (seed §3.3.1: k = 100 sweeps, 81 features over 4
//! variables) after one failed execution (one negative example): over all of its examples, or
//! over the batch and a class-balanced reservoir of at most 500 older examples per class
//! (`bound_training`), for sets of 1000 and 5000 examples (4 in 5 positive).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::hint::black_box;

use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use skillbus_learn::{InitiationClassifier, LogisticClassifier, LogisticConfig};

const BOUNDS: [(f64, f64); 4] = [(0.0, 1.0), (0.0, 1.0), (-1.0, 1.0), (-1.0, 1.0)];

fn state(rng: &mut ChaCha8Rng) -> Vec<f64> {
    vec![
        rng.random::<f64>(),
        rng.random::<f64>(),
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
    ]
}

/// A classifier trained on `n` examples, bounded to `per_class` from then on.
fn trained(n: usize, per_class: Option<usize>) -> LogisticClassifier {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let examples: Vec<(Vec<f64>, bool)> = (0..n).map(|i| (state(&mut rng), i % 5 != 0)).collect();
    let mut c = LogisticClassifier::new(BOUNDS.to_vec(), LogisticConfig::default()).unwrap();
    c.add_examples(&examples).unwrap();
    c.bound_training(per_class);
    c
}

fn bench(c: &mut Criterion) {
    let failure = state(&mut ChaCha8Rng::seed_from_u64(2));
    for n in [1000, 5000] {
        for (name, bound) in [("all", None), ("reservoir-500", Some(500))] {
            let set = trained(n, bound);
            c.bench_function(&format!("one failure, {n} examples, {name}"), |b| {
                b.iter_batched(
                    || set.clone(),
                    |mut s| {
                        s.add_example(black_box(&failure), false).unwrap();
                        s
                    },
                    BatchSize::LargeInput,
                );
            });
        }
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = bench
}
criterion_main!(benches);
