//! Training a converged set further over a bounded sample ([`InitiationClassifier::bound_training`]):
//! a state the option keeps failing from leaves the set while the set keeps its positives, and
//! the rows held stay bounded — for both classifiers, which share the bound; and forgetting the
//! δ_max positives around a failed start.

use super::*;

/// Positives over x ≥ 0.6 of the unit square, a few failures at the left edge.
fn positives(n: usize, offset: usize) -> Vec<(Vec<f64>, bool)> {
    (0..n)
        .map(|i| {
            let k = i + offset;
            let x = 0.6 + 0.4 * ((k * 37) % 101) as f64 / 100.0;
            let y = ((k * 53) % 97) as f64 / 96.0;
            (vec![x, y], true)
        })
        .collect()
}

fn learned(c: &mut dyn InitiationClassifier) {
    for b in 0..4 {
        c.add_examples(&positives(100, 100 * b)).unwrap();
        c.add_example(&[0.02, 0.3 * b as f64], false).unwrap();
    }
}

fn check(c: &mut dyn InitiationClassifier, name: &str) {
    let failing = [0.5, 0.5];
    learned(c);
    assert!(
        c.predict(&failing).unwrap(),
        "{name}: the failing state starts in the set"
    );
    c.bound_training(Some(100));
    let mut excluded = false;
    for round in 0..10 {
        // Each failure from the state, then a successful execution elsewhere.
        c.add_example(&failing, false).unwrap();
        c.add_examples(&positives(50, 1000 + 50 * round)).unwrap();
        let inside = c.predict(&failing).unwrap();
        assert!(!(excluded && inside), "{name}: it came back");
        excluded |= !inside;
    }
    assert!(excluded, "{name}: the failing state stayed in");
    // The positives are kept: every one, old and new, is still in the set.
    for (p, _) in positives(400, 0).iter().chain(&positives(500, 1000)) {
        assert!(c.predict(p).unwrap(), "{name}: lost positive {p:?}");
    }
    assert_eq!(c.examples(), 4 * 101 + 10 * 51, "{name}");
}

#[test]
fn a_failed_start_leaves_a_bounded_set_that_keeps_its_positives() {
    let mut l = LogisticClassifier::new(
        vec![(0.0, 1.0); 2],
        LogisticConfig {
            weighting: ClassWeighting::Balanced,
            ..LogisticConfig::default()
        },
    )
    .unwrap();
    check(&mut l, "logistic");
    assert!(l.data().len() <= 200, "held {}", l.data().len());
    let mut s = SvmClassifier::new(vec![(0.0, 1.0); 2], SvmConfig::default()).unwrap();
    check(&mut s, "svm");
    assert!(s.data().len() <= 200, "held {}", s.data().len());
}

#[test]
fn forgetting_positives_near_a_failure_empties_its_ball_only() {
    let mut l = LogisticClassifier::new(vec![(0.0, 1.0); 2], LogisticConfig::default()).unwrap();
    let mut s = SvmClassifier::new(vec![(0.0, 1.0); 2], SvmConfig::default()).unwrap();
    for c in [&mut l as &mut dyn InitiationClassifier, &mut s] {
        learned(c);
        c.set_max_distance(Some(0.1));
        let start = [0.8, 0.5];
        assert!(c.predict(&start).unwrap() && !c.near_negative(&start, 0.1));
        c.add_example(&start, false).unwrap();
        assert!(c.near_negative(&[0.85, 0.5], 0.1) && !c.near_negative(&[0.95, 0.5], 0.1));
        let removed = c.forget_positives_near(&start, 0.1);
        assert!(removed > 0);
        assert!(!c.predict(&start).unwrap(), "the failed start left the set");
        assert!(
            c.predict(&[0.8, 0.9]).unwrap(),
            "elsewhere the set is unchanged"
        );
        // The forgotten positives stay counted (the set is not "untrained") and in the data.
        assert_eq!(c.examples(), 4 * 101 + 1);
        assert_eq!(c.to_msg().positives.len(), 400 - removed);
    }
}
