//! The applicability index alone (no bus, no database): `applicable` over 10 000 and 100 000
//! skills of the library benchmark's population (random initiation balls over Pinball), and
//! the same evaluation one classifier at a time with `accepts` + `score`, the way the index
//! did it before the shared-features scorer.

use criterion::{Criterion, criterion_group, criterion_main};
use skillbus_learn::classifier::{accepts, score};
use skillbus_library::synth::random_skill;
use skillbus_library::{Index, IndexChange, IndexEntry};

fn index(n: u64) -> (Index, Vec<IndexEntry>) {
    let index = Index::default();
    let entries: Vec<IndexEntry> = (0..n)
        .map(|i| {
            let s = random_skill(&format!("s{i}"), i);
            IndexEntry {
                version: s.version,
                abstraction: s.abstraction.name.clone(),
                tags: s.tags.clone(),
                initiation: s.initiation,
            }
        })
        .collect();
    index.apply(
        entries
            .iter()
            .enumerate()
            .map(|(i, e)| IndexChange::Upsert {
                env: "pinball".into(),
                id: format!("s{i}"),
                entry: e.clone(),
            }),
    );
    (index, entries)
}

fn bench(c: &mut Criterion) {
    let state = [0.5, 0.5, 0.0, 0.0];
    for n in [10_000u64, 100_000] {
        let (idx, entries) = index(n);
        c.bench_function(&format!("applicable over {n} skills"), |b| {
            b.iter(|| idx.applicable("pinball", &state, None, None, 10))
        });
        if n == 10_000 {
            c.bench_function("one at a time, accepts + score, 10000 skills", |b| {
                b.iter(|| {
                    entries
                        .iter()
                        .filter(|e| accepts(&e.initiation, &state).unwrap_or(false))
                        .map(|e| score(&e.initiation, &state).unwrap_or(0.0))
                        .sum::<f64>()
                })
            });
        }
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
