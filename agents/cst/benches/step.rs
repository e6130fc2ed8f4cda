//! Time per segmenter step, reported per particle (criterion throughput = the mean number of
//! live particles): 1-D piecewise-linear regression (2 features), four 1-variable abstractions
//! (3 features each), and a Pinball-sized model (4 variables, 1st-order full Fourier basis =
//! 16 features, γ = 0.99, seed §5.3's k = 100 and N/M = 50/30) without and with merge
//! statistics over a 3rd-order basis (256 features).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use skillbus_cst::synthetic::{abstraction_models, abstraction_segments, piecewise_linear};
use skillbus_cst::{Model, NoisePrior, SegmentBasis, Segmenter, SegmenterConfig};
use skillbus_learn::AbstractionMap;
use skillbus_wire::msg::{Abstraction, FourierKind, FourierSpec, StateFeature};

fn pinball_model(merge_order: Option<u32>) -> Model {
    let abs = Abstraction {
        name: "pinball".into(),
        features: (0..4).map(StateFeature::Var).collect(),
        bounds: vec![(0.0, 1.0); 4],
        actions: None,
        fourier: FourierSpec {
            order: merge_order.unwrap_or(1),
            kind: FourierKind::Full,
        },
    };
    let model = Model::from_abstraction(AbstractionMap::new(&abs, 4, 5).unwrap(), 1).unwrap();
    if merge_order.is_some() {
        model
    } else {
        model.without_merge_basis()
    }
}

/// Benches `seg` stepping through `data` (cycled) after a warm-up that fills the filter.
fn bench_case(c: &mut Criterion, name: &str, mut seg: Segmenter, data: Vec<(Vec<f64>, f64)>) {
    let mut i = 0usize;
    let mut particles = 0usize;
    let warm = 2000;
    for _ in 0..warm {
        let (x, y) = &data[i % data.len()];
        seg.step(x, *y).unwrap();
        particles += seg.particles();
        i += 1;
    }
    let mut group = c.benchmark_group("cst_step");
    group.throughput(Throughput::Elements((particles / warm) as u64));
    group.bench_function(name, |b| {
        b.iter(|| {
            let (x, y) = &data[i % data.len()];
            seg.step(black_box(x), black_box(*y)).unwrap();
            i += 1;
        });
    });
    group.finish();
}

fn benches(c: &mut Criterion) {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let cps: Vec<usize> = (1..100).map(|k| k * 500).collect();
    let lin = piecewise_linear(&mut rng, 50_000, &cps, 1.0);
    let lin_data: Vec<_> = lin.states.into_iter().zip(lin.targets).collect();
    let line = Model::on_state(
        "line",
        SegmentBasis::polynomial(1, vec![(0.0, 50_000.0)]).unwrap(),
    );
    let cfg =
        SegmenterConfig::regression(500.0, NoisePrior::from_variance(1.0, 0.001, 1e4).unwrap());
    bench_case(
        c,
        "line_1d_N100_M50",
        Segmenter::new(vec![line], cfg).unwrap(),
        lin_data,
    );

    let abs = abstraction_segments(&mut rng, 4, 400, 150, 0.3);
    let abs_data: Vec<_> = abs.states.into_iter().zip(abs.targets).collect();
    let cfg = SegmenterConfig::regression(
        100.0,
        NoisePrior::from_variance(0.09, 0.001, 100.0).unwrap(),
    );
    let models: Vec<Model> = abstraction_models(4, 2, 5)
        .unwrap()
        .into_iter()
        .map(Model::without_merge_basis)
        .collect();
    bench_case(
        c,
        "4_abstractions_N100_M50",
        Segmenter::new(models, cfg).unwrap(),
        abs_data,
    );

    let pin_data: Vec<_> = (0..20_000)
        .map(|_| {
            (
                (0..4).map(|_| rng.random::<f64>()).collect::<Vec<f64>>(),
                -1.0,
            )
        })
        .collect();
    let cfg = SegmenterConfig {
        gamma: 0.99,
        expected_length: 100.0,
        prior: NoisePrior::from_variance(225.0, 1e-4, 100.0).unwrap(),
        max_particles: 50,
        kept_particles: 30,
        seed: 0,
    };
    for (name, merge) in [
        ("pinball_16f_N50_M30", None),
        ("pinball_16f_merge256_N50_M30", Some(3)),
    ] {
        let seg = Segmenter::new(vec![pinball_model(merge)], cfg.clone()).unwrap();
        bench_case(c, name, seg, pin_data.clone());
    }
}

criterion_group! {
    name = cst;
    config = Criterion::default().measurement_time(Duration::from_secs(4)).warm_up_time(Duration::from_secs(1));
    targets = benches
}
criterion_main!(cst);
