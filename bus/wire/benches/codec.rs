//! Codec benchmark: ciborium vs cbor4ii vs minicbor-serde on Transition, a 256-step BatchReply and
//! SkillDef, encode and
//! decode. The bus uses the fastest correct one (see `src/codec.rs`).
#![allow(clippy::unwrap_used)]

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use serde::{Serialize, de::DeserializeOwned};
use skillbus_wire::msg::*;
use std::hint::black_box;

/// A skill as skill chaining produces it in Pinball: 5 actions × 256 weights (3rd-order Fourier
/// over 4 variables), an 81-weight logistic initiation classifier.
fn skill() -> SkillDef {
    let fourier = FourierSpec {
        order: 3,
        kind: FourierKind::Full,
    };
    SkillDef {
        id: "pinball-o3".into(),
        name: "reach o2".into(),
        version: 4,
        env: "pinball".into(),
        abstraction: Abstraction {
            name: "full".into(),
            features: (0..4).map(StateFeature::Var).collect(),
            bounds: vec![(0.0, 1.0), (0.0, 1.0), (-1.0, 1.0), (-1.0, 1.0)],
            actions: None,
            fourier,
        },
        policy: LinearPolicy {
            fourier,
            weights: (0..5)
                .map(|a| (0..256).map(|i| (i * a) as f64 * 0.013 - 1.7).collect())
                .collect(),
        },
        initiation: Classifier {
            kind: ClassifierKind::Logistic,
            degree: 2,
            bounds: vec![(0.0, 1.0), (0.0, 1.0), (-1.0, 1.0), (-1.0, 1.0)],
            weights: (0..81).map(|i| i as f64 * 0.1 - 4.0).collect(),
            max_distance: Some(0.1),
            positives: vec![vec![0.5, 0.5, 0.0, 0.1]; 20],
        },
        termination: Termination::InitiationOf("pinball-o2".into()),
        parent: Some("pinball-o2".into()),
        tags: vec!["chaining".into()],
        provenance: Provenance {
            agent: "chaining".into(),
            trajectories: vec![],
            note: String::new(),
        },
        created_ms: 1_765_000_000_000,
        replay: None,
    }
}

fn ciborium_enc<T: Serialize>(v: &T) -> Vec<u8> {
    let mut b = Vec::new();
    ciborium::into_writer(v, &mut b).unwrap();
    b
}
fn ciborium_dec<T: DeserializeOwned>(b: &[u8]) -> Result<T, String> {
    ciborium::from_reader(b).map_err(|e| e.to_string())
}
fn cbor4ii_enc<T: Serialize>(v: &T) -> Vec<u8> {
    cbor4ii::serde::to_vec(Vec::new(), v).unwrap()
}
fn cbor4ii_dec<T: DeserializeOwned>(b: &[u8]) -> Result<T, String> {
    cbor4ii::serde::from_slice(b).map_err(|e| e.to_string())
}
fn minicbor_enc<T: Serialize>(v: &T) -> Vec<u8> {
    minicbor_serde::to_vec(v).unwrap()
}
fn minicbor_dec<T: DeserializeOwned>(b: &[u8]) -> Result<T, String> {
    minicbor_serde::from_slice(b).map_err(|e| e.to_string())
}

type Enc<T> = fn(&T) -> Vec<u8>;
type Dec<T> = fn(&[u8]) -> Result<T, String>;

fn bench_type<T: Serialize + DeserializeOwned + PartialEq + std::fmt::Debug>(
    c: &mut Criterion,
    name: &str,
    v: T,
) {
    let codecs: [(&str, Enc<T>, Dec<T>); 3] = [
        ("ciborium", ciborium_enc::<T>, ciborium_dec::<T>),
        ("cbor4ii", cbor4ii_enc::<T>, cbor4ii_dec::<T>),
        ("minicbor-serde", minicbor_enc::<T>, minicbor_dec::<T>),
    ];
    let mut g = c.benchmark_group(name);
    g.throughput(Throughput::Elements(1));
    for (codec, enc, dec) in codecs {
        let bytes = enc(&v);
        // Correctness first: each codec must round-trip, and decode what the others write (a
        // foreign client's CBOR library may write floats in their shortest form, as ciborium does).
        assert_eq!(dec(&bytes).as_ref(), Ok(&v), "{codec} round trip");
        for (other, oenc, _) in codecs {
            let ok = dec(&oenc(&v)).as_ref() == Ok(&v);
            eprintln!(
                "{name}: {codec} decodes {other}'s output: {}",
                if ok { "yes" } else { "NO" }
            );
        }
        eprintln!("{name}: {codec} writes {} bytes", bytes.len());
        g.bench_function(format!("{codec}/encode"), |b| b.iter(|| enc(black_box(&v))));
        g.bench_function(format!("{codec}/decode"), |b| {
            b.iter(|| dec(black_box(&bytes)))
        });
    }
    g.finish();
}

/// A reply to a batch of 256 Pinball steps (the vector benchmark's size).
fn batch_reply() -> BatchReply {
    let mut reply = BatchReply::default();
    for slot in 0..256 {
        let mut tr = Transition::example();
        tr.t = u64::from(slot) * 3;
        tr.state[0] += f64::from(slot) * 1e-3;
        reply.steps.push(slot, &tr);
    }
    reply
}

fn codecs(c: &mut Criterion) {
    bench_type(c, "transition", Transition::example());
    bench_type(c, "batch-reply-256", batch_reply());
    bench_type(c, "skilldef", skill());
}

criterion_group!(benches, codecs);
criterion_main!(benches);
