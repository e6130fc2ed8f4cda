//! Tests of the segmenter: the particle filter against an exhaustive Viterbi recursion,
//! storage-order independence, forced changepoints, bounded particles, refused inputs.
#![allow(clippy::unwrap_used)]

use super::*;
use crate::basis::SegmentBasis;
use crate::prior::NoisePrior;
use rand::{Rng, SeedableRng};
use rand_distr_free::normal;

/// Box–Muller (the crate does not depend on rand_distr).
mod rand_distr_free {
    use rand::Rng;
    pub fn normal<R: Rng + ?Sized>(rng: &mut R) -> f64 {
        let u1: f64 = 1.0 - rng.random::<f64>();
        let u2: f64 = rng.random();
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }
}

fn models() -> Vec<Model> {
    vec![
        Model::on_state(
            "linear",
            SegmentBasis::polynomial(1, vec![(0.0, 1.0)]).unwrap(),
        ),
        Model::on_state(
            "quadratic",
            SegmentBasis::polynomial(2, vec![(0.0, 1.0)]).unwrap(),
        ),
    ]
}

fn config(n: usize, m: usize) -> SegmenterConfig {
    SegmenterConfig {
        max_particles: n,
        kept_particles: m,
        ..SegmenterConfig::regression(30.0, NoisePrior::from_variance(0.25, 0.05, 100.0).unwrap())
    }
}

/// A step signal with noise: level 0 on 0..split, 3 after; x = t / len.
fn step_signal(len: usize, split: usize, seed: u64) -> Vec<(f64, f64)> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    (0..len)
        .map(|t| {
            let level = if t < split { 0.0 } else { 3.0 };
            (t as f64 / len as f64, level + 0.5 * normal(&mut rng))
        })
        .collect()
}

/// Eq. 5.1–5.2 over every (j, q), with statistics rebuilt from the data.
fn exhaustive(data: &[(f64, f64)], models: &[Model], cfg: &SegmenterConfig) -> f64 {
    let length = LengthPrior::with_expected_length(cfg.expected_length).unwrap();
    let ln_q = -(models.len() as f64).ln();
    let mut ws = Workspace::new();
    let mut map = vec![0.0f64; data.len()];
    for t in 0..data.len() {
        let mut best = f64::NEG_INFINITY;
        for j in 0..=t {
            let prev = if j == 0 { 0.0 } else { map[j - 1] };
            for model in models {
                let basis = model.segment_basis();
                let mut s = SegmentStats::new(basis.len(), cfg.gamma);
                for &(x, y) in &data[j..=t] {
                    s.push(&basis.eval(&[x]), y);
                }
                let lp = length.ln_survival(t - j + 1)
                    + log_marginal(&s, &cfg.prior, &mut ws).unwrap()
                    + ln_q
                    + prev;
                best = best.max(lp);
            }
        }
        map[t] = best + length.ln_hazard();
    }
    map[data.len() - 1]
}

#[test]
fn without_resampling_the_filter_is_the_exact_viterbi_recursion() {
    let data = step_signal(40, 17, 1);
    let cfg = config(10_000, 5_000);
    let mut seg = Segmenter::new(models(), cfg.clone()).unwrap();
    for &(x, y) in &data {
        seg.step(&[x], y).unwrap();
    }
    assert_eq!(seg.resamples(), 0);
    let want = exhaustive(&data, &models(), &cfg);
    assert!(
        (seg.log_map() - want).abs() < 1e-9,
        "{} vs {want}",
        seg.log_map()
    );
    // The path's segments tile the data.
    let segs = seg.segments();
    assert_eq!(segs[0].start, 0);
    assert_eq!(segs.last().unwrap().end, 40);
    for pair in segs.windows(2) {
        assert_eq!(pair[0].end, pair[1].start);
    }
    assert_eq!(seg.changepoints(), vec![17]);
}

#[test]
fn particles_stay_bounded_and_the_changepoint_is_found() {
    let data = step_signal(600, 350, 2);
    let mut seg = Segmenter::new(models(), config(40, 20)).unwrap();
    for &(x, y) in &data {
        seg.step(&[x], y).unwrap();
        assert!(seg.particles() < 40 + 2);
    }
    assert!(seg.resamples() > 0);
    let cps = seg.changepoints();
    assert_eq!(cps.len(), 1, "{cps:?}");
    assert!(cps[0].abs_diff(350) <= 3, "{cps:?}");
    let segs = seg.segments();
    assert_eq!(segs[0].stats.points(), cps[0] as u64);
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(24))]

    /// Shuffling the particle storage before every step changes nothing, bit for bit.
    #[test]
    fn results_do_not_depend_on_particle_storage_order(
        seed in 0u64..1_000_000,
        split in 20usize..140,
        n in 8usize..40,
        keep in 0.2f64..0.8,
    ) {
        let m = ((n as f64 * keep) as usize).max(1);
        let data = step_signal(160, split, seed);
        let cfg = SegmenterConfig { seed, ..config(n, m) };
        let mut plain = Segmenter::new(models(), cfg.clone()).unwrap();
        let mut shuffled = Segmenter::new(models(), cfg).unwrap();
        for (t, &(x, y)) in data.iter().enumerate() {
            plain.step(&[x], y).unwrap();
            shuffled.shuffle_storage(seed ^ t as u64);
            shuffled.step(&[x], y).unwrap();
            proptest::prop_assert_eq!(plain.log_map().to_bits(), shuffled.log_map().to_bits());
        }
        proptest::prop_assert_eq!(plain.segments(), shuffled.segments());
    }
}

#[test]
fn forced_changepoints_cut_and_restrict_models() {
    let data = step_signal(100, 1000, 4);
    let mut seg = Segmenter::new(models(), config(60, 30)).unwrap();
    for (t, &(x, y)) in data.iter().enumerate() {
        let control = StepControl {
            force_changepoint: t == 50,
            models: (t >= 50).then_some(&[1usize][..]),
            changepoint_log_bias: 0.0,
        };
        seg.step_with(&[x], y, &control).unwrap();
    }
    let segs = seg.segments();
    assert!(seg.changepoints().contains(&50), "{:?}", seg.changepoints());
    assert!(segs.iter().filter(|s| s.start >= 50).all(|s| s.model == 1));
}

#[test]
fn refuses_bad_steps_and_configs() {
    let mut seg = Segmenter::new(models(), config(10, 5)).unwrap();
    assert!(matches!(
        seg.step(&[0.0, 1.0], 1.0),
        Err(CstError::Dimension { .. })
    ));
    assert!(matches!(
        seg.step(&[f64::NAN], 1.0),
        Err(CstError::NonFinite { .. })
    ));
    assert!(matches!(
        seg.step(&[0.0], f64::INFINITY),
        Err(CstError::NonFinite { .. })
    ));
    let bad = StepControl {
        models: Some(&[7]),
        ..StepControl::default()
    };
    assert!(matches!(
        seg.step_with(&[0.0], 1.0, &bad),
        Err(CstError::UnknownModel { index: 7, .. })
    ));
    assert_eq!(seg.steps(), 0);
    assert!(matches!(
        Segmenter::new(vec![], config(10, 5)),
        Err(CstError::NoModels)
    ));
    assert!(Segmenter::new(models(), config(10, 10)).is_err());
    let two_d = Model::on_state(
        "2d",
        SegmentBasis::polynomial(1, vec![(0.0, 1.0); 2]).unwrap(),
    );
    let mut mixed = models();
    mixed.push(two_d);
    assert!(matches!(
        Segmenter::new(mixed, config(10, 5)),
        Err(CstError::Model { .. })
    ));
}

#[test]
fn merge_statistics_are_those_of_the_segment_over_the_merge_basis() {
    let merge_basis = SegmentBasis::polynomial(3, vec![(0.0, 1.0)]).unwrap();
    let model = Model::on_state(
        "linear",
        SegmentBasis::polynomial(1, vec![(0.0, 1.0)]).unwrap(),
    )
    .with_merge_basis(merge_basis.clone())
    .unwrap();
    let cfg = SegmenterConfig {
        gamma: 0.9,
        expected_length: 20.0,
        ..config(40, 20)
    };
    let mut seg = Segmenter::new(vec![model], cfg).unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
    let data: Vec<(f64, f64)> = (0..300)
        .map(|t| {
            let level = if (t / 60) % 2 == 0 { 0.0 } else { 4.0 };
            (rng.random::<f64>(), level + rng.random_range(-1.0..1.0))
        })
        .collect();
    for (k, &(x, y)) in data.iter().enumerate() {
        seg.step(&[x], y).unwrap();
        if k == 150 {
            // Midway too: the open segment's statistics.
            let last = seg.segments().pop().unwrap();
            check_merge_stats(&last, &data, &merge_basis);
        }
    }
    let segs = seg.segments();
    assert!(segs.len() >= 3, "{:?}", seg.changepoints());
    for s in &segs {
        check_merge_stats(s, &data, &merge_basis);
    }
}

/// The merge statistics equal Fig. 5.4's over the segment's own data and the merge basis.
fn check_merge_stats(s: &Segment, data: &[(f64, f64)], basis: &SegmentBasis) {
    let merge = s.merge_stats.as_ref().unwrap();
    let mut direct = SegmentStats::new(basis.len(), s.stats.gamma());
    for &(x, y) in &data[s.start..s.end] {
        direct.push(&basis.eval(&[x]), y);
    }
    let tol = 1e-9 * (1.0 + direct.sum_r2());
    assert_eq!(merge.points(), direct.points());
    assert!(
        (merge.a() - direct.a()).abs().max() < tol,
        "segment {}..{}",
        s.start,
        s.end
    );
    assert!(
        (merge.b() - direct.b()).abs().max() < tol,
        "segment {}..{}",
        s.start,
        s.end
    );
    assert!((merge.z() - direct.z()).abs().max() < tol);
    assert!((merge.sum_r2() - direct.sum_r2()).abs() < tol);
    assert!((merge.tr2() - direct.tr2()).abs() < tol);
}
