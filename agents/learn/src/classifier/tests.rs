//! Learning initiation sets: both classifiers separate a known region in 2-D, the SVM agrees
//! with the logistic classifier on separable data, "true everywhere" before data, δ_max, the
//! weight-change measure, and the wire form evaluating like the learner.

use super::*;
use crate::error::LearnError;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const UNIT: [(f64, f64); 2] = [(0.0, 1.0), (0.0, 1.0)];

fn in_disc(p: &[f64]) -> bool {
    (p[0] - 0.5).powi(2) + (p[1] - 0.5).powi(2) <= 0.3 * 0.3
}

fn samples(n: usize, seed: u64, label: impl Fn(&[f64]) -> Option<bool>) -> Vec<(Vec<f64>, bool)> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out = Vec::new();
    while out.len() < n {
        let p = vec![rng.random::<f64>(), rng.random::<f64>()];
        if let Some(y) = label(&p) {
            out.push((p, y));
        }
    }
    out
}

fn grid() -> Vec<Vec<f64>> {
    (0..=50)
        .flat_map(|i| (0..=50).map(move |j| vec![f64::from(i) / 50.0, f64::from(j) / 50.0]))
        .collect()
}

fn accuracy(c: &mut dyn InitiationClassifier, truth: impl Fn(&[f64]) -> bool) -> f64 {
    let g = grid();
    let right = g
        .iter()
        .filter(|p| c.predict(p).unwrap() == truth(p))
        .count();
    right as f64 / g.len() as f64
}

fn logistic(weighting: ClassWeighting) -> LogisticClassifier {
    LogisticClassifier::new(
        UNIT.to_vec(),
        LogisticConfig {
            weighting,
            ..LogisticConfig::default()
        },
    )
    .unwrap()
}

#[test]
fn seed_parameters_and_feature_count() {
    let c = LogisticClassifier::new(vec![(0.0, 1.0); 4], LogisticConfig::default()).unwrap();
    assert_eq!(c.data().poly().len(), 81);
    let cfg = c.config();
    assert_eq!(
        (cfg.degree, cfg.learning_rate, cfg.sweeps_per_point),
        (2, 0.1, 100)
    );
    assert_eq!(cfg.weighting, ClassWeighting::Seed);
}

#[test]
fn bad_settings_are_refused_by_name() {
    for eta in [0.0, -0.1, f64::NAN] {
        let bad = LogisticConfig {
            learning_rate: eta,
            ..LogisticConfig::default()
        };
        let e = LogisticClassifier::new(UNIT.to_vec(), bad).unwrap_err();
        assert!(
            matches!(
                e,
                LearnError::Parameter {
                    name: "learning_rate",
                    ..
                }
            ),
            "{e}"
        );
    }
    for c in [0.0, f64::INFINITY] {
        let bad = SvmConfig {
            c,
            ..SvmConfig::default()
        };
        let e = SvmClassifier::new(UNIT.to_vec(), bad).unwrap_err();
        assert!(matches!(e, LearnError::Parameter { name: "c", .. }), "{e}");
    }
}

#[test]
fn true_everywhere_before_data() {
    let mut l = logistic(ClassWeighting::Seed);
    let mut s = SvmClassifier::new(UNIT.to_vec(), SvmConfig::default()).unwrap();
    for c in [&mut l as &mut dyn InitiationClassifier, &mut s] {
        assert!(c.predict(&[0.3, 0.9]).unwrap());
        assert!(c.predict(&[-5.0, 7.0]).unwrap());
        assert_eq!(c.to_msg().kind, skillbus_wire::msg::ClassifierKind::Always);
        assert!(c.weights().is_empty());
        assert!(matches!(
            c.predict(&[0.3]),
            Err(LearnError::Dimension { .. })
        ));
    }
}

#[test]
fn logistic_learns_a_disc() {
    let data = samples(300, 1, |p| Some(in_disc(p)));
    for w in [ClassWeighting::Seed, ClassWeighting::Balanced] {
        let mut c = logistic(w);
        c.add_examples(&data).unwrap();
        // SGD with weights below 1 converges slowly; the seed's k = 100 sweeps per point over
        // a growing set amounts to many more sweeps than this.
        c.sweep(2000);
        let acc = accuracy(&mut c, in_disc);
        assert!(acc >= 0.95, "{w:?}: accuracy {acc}");
    }
}

#[test]
fn svm_learns_a_disc() {
    let data = samples(300, 2, |p| Some(in_disc(p)));
    let mut c = SvmClassifier::new(UNIT.to_vec(), SvmConfig::default()).unwrap();
    c.add_examples(&data).unwrap();
    let acc = accuracy(&mut c, in_disc);
    assert!(acc >= 0.95, "accuracy {acc}");
}

#[test]
fn svm_agrees_with_logistic_on_separable_data() {
    // Half-plane x + y < 1 with a margin: no sample within 0.05 of the boundary.
    let margin = |p: &[f64]| {
        let d = (p[0] + p[1] - 1.0) / 2f64.sqrt();
        (d.abs() > 0.05).then_some(d < 0.0)
    };
    let data = samples(400, 3, margin);
    let mut l = logistic(ClassWeighting::Balanced);
    l.add_examples(&data).unwrap();
    l.sweep(400);
    let mut s = SvmClassifier::new(UNIT.to_vec(), SvmConfig::default()).unwrap();
    s.add_examples(&data).unwrap();
    for (x, y) in &data {
        assert_eq!(s.predict(x).unwrap(), *y, "SVM separates the training data");
    }
    let g = grid();
    let agree = g
        .iter()
        .filter(|p| l.predict(p).unwrap() == s.predict(p).unwrap())
        .count();
    let frac = agree as f64 / g.len() as f64;
    assert!(frac >= 0.98, "agreement {frac}");
}

#[test]
fn wire_form_evaluates_like_the_learner() {
    let data = samples(120, 4, |p| Some(in_disc(p)));
    let mut l = logistic(ClassWeighting::Seed);
    l.add_examples(&data).unwrap();
    let mut s = SvmClassifier::new(UNIT.to_vec(), SvmConfig::default()).unwrap();
    s.add_examples(&data).unwrap();
    for c in [&mut l as &mut dyn InitiationClassifier, &mut s] {
        c.set_max_distance(Some(0.1));
        let msg = c.to_msg();
        assert_eq!(msg.weights.len(), 9);
        assert_eq!(msg.max_distance, Some(0.1));
        for p in grid() {
            assert_eq!(
                accepts(&msg, &p).unwrap(),
                c.predict(&p).unwrap(),
                "at {p:?}"
            );
            assert!((score(&msg, &p).unwrap() - c.score(&p).unwrap()).abs() < 1e-12);
        }
    }
}

#[test]
fn max_distance_limits_to_positive_neighbourhoods() {
    let mut c = logistic(ClassWeighting::Uniform);
    c.add_example(&[0.5, 0.5], true).unwrap();
    // One positive: the whole plane scores positive.
    assert!(c.predict(&[0.9, 0.1]).unwrap());
    c.set_max_distance(Some(0.1));
    assert!(c.predict(&[0.55, 0.5]).unwrap());
    assert!(!c.predict(&[0.9, 0.1]).unwrap());
}

#[test]
fn per_point_rule_and_weight_change() {
    // One example, k = 100 sweeps with η = 0.1 from w = 0 on φ = (1, y, y², x, …) at the origin
    // (φ = e_0): w_0 follows w ← w + 0.1 c (1 − σ(w)), c = f₊ = 1 (seed weighting).
    let mut c = logistic(ClassWeighting::Seed);
    c.mark();
    c.add_example(&[0.0, 0.0], true).unwrap();
    let mut w0 = 0.0;
    for _ in 0..100 {
        w0 += 0.1 * (1.0 - sigmoid(w0));
    }
    assert!((c.weights()[0] - w0).abs() < 1e-12);
    assert!(c.weights()[1..].iter().all(|&w| w == 0.0));
    // Mean |Δw| over 9 weights since the mark (before data = 0).
    assert!((c.weight_change() - w0 / 9.0).abs() < 1e-12);
    c.mark();
    assert_eq!(c.weight_change(), 0.0);
}

#[test]
fn seed_weighting_changes_the_fit_as_written() {
    // Two positives and one negative at the origin (features e_0 for both).
    // Seed weighting: positives ×2/3, negative ×1/3 → w_0 grows; balanced: ×1/3 and ×2/3 → the
    // two classes pull equally and w_0 stays 0.
    let pts = [
        (vec![0.0, 0.0], true),
        (vec![0.0, 0.0], true),
        (vec![0.0, 0.0], false),
    ];
    let mut seed = logistic(ClassWeighting::Seed);
    seed.add_examples(&pts).unwrap();
    let mut bal = logistic(ClassWeighting::Balanced);
    bal.add_examples(&pts).unwrap();
    assert!(seed.weights()[0] > 0.1, "{}", seed.weights()[0]);
    assert!(bal.weights()[0].abs() < 0.05, "{}", bal.weights()[0]);
}
