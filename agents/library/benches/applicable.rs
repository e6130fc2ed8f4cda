//! The applicability index alone (no bus, no database): `applicable` over 10 000 and 100 000
//! skills of the library benchmark's population (random initiation balls over Pinball), and
//! the same evaluation one classifier at a time with `accepts` + `score`, the way the index
//! did it before the shared-features scorer; then a store's whole answer in process (the index,
//! the best ten records read from SQLite, and the reply encoded), without the bus.

#![allow(clippy::expect_used)]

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
            // The states of `skillbus library bench`: uniform over the table and velocities.
            let mut rng = skillbus_library::synth::SplitMix(7);
            let states: Vec<[f64; 4]> = (0..256)
                .map(|_| {
                    let (x, y) = (rng.unit(), rng.unit());
                    [x, y, rng.unit() * 2.0 - 1.0, rng.unit() * 2.0 - 1.0]
                })
                .collect();
            let mut k = 0;
            c.bench_function("applicable over 10000 skills, random states", |b| {
                b.iter(|| {
                    k = (k + 1) % states.len();
                    idx.applicable("pinball", &states[k], None, None, 10)
                })
            });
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

/// A store's `applicable` answer, encoded as it goes on the wire, over 10 000 skills.
fn store(c: &mut Criterion) {
    use skillbus_library::params::ApplicableQuery;
    use skillbus_library::synth::pinball_spec;
    use skillbus_library::{Origin, Store};
    let dir = tempfile::tempdir().expect("a scratch folder");
    let mut store = Store::open(&dir.path().join("lib.db")).expect("a store");
    store
        .register_env("pinball", pinball_spec())
        .expect("the env");
    let items = (0..10_000u64)
        .map(|i| (random_skill(&format!("s{i}"), i), Origin::Put))
        .collect();
    store.put_batch(items).expect("the skills");
    let reader = store.reader().expect("a reader");
    let q = ApplicableQuery {
        state: vec![0.5, 0.5, 0.0, 0.0],
        abstraction: None,
        tag: None,
        limit: 10,
    };
    c.bench_function(
        "store answer, 10000 skills (index + records + encoding)",
        |b| {
            b.iter(|| {
                let list = reader.applicable("pinball", &q).expect("an answer");
                skillbus_bus::codec::encode(&list).expect("encoded").len()
            })
        },
    );
    c.bench_function("store answer, the env's spec only", |b| {
        b.iter(|| reader.env("pinball").expect("the env").is_some())
    });
    c.bench_function("store answer, records of the best 10 only", |b| {
        let hits = reader.applicable("pinball", &q).expect("an answer");
        b.iter(|| {
            hits.skills
                .iter()
                .map(|s| reader.get(&s.record.skill.id, Some(s.record.skill.version)))
                .filter(Result::is_ok)
                .count()
        })
    });
}

criterion_group!(benches, bench, store);
criterion_main!(benches);
