//! Tests of the Fourier basis: hand-computed features, counts, enumeration order, step sizes,
//! and agreement of the fast (angle-addition) and direct evaluations.

use super::*;
use proptest::prelude::*;

fn full(order: u32, bounds: Vec<(f64, f64)>) -> FourierBasis {
    FourierBasis::new(
        FourierSpec {
            order,
            kind: FourierKind::Full,
        },
        bounds,
    )
    .unwrap()
}

fn independent(order: u32, bounds: Vec<(f64, f64)>) -> FourierBasis {
    FourierBasis::new(
        FourierSpec {
            order,
            kind: FourierKind::Independent,
        },
        bounds,
    )
    .unwrap()
}

fn close(a: &[f64], b: &[f64], tol: f64) {
    assert_eq!(a.len(), b.len());
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        assert!((x - y).abs() <= tol, "feature {i}: {x} vs {y}");
    }
}

#[test]
fn counts_match_the_seed() {
    assert_eq!(full(4, vec![(0.0, 1.0); 4]).len(), 625);
    assert_eq!(full(3, vec![(0.0, 1.0); 4]).len(), 256);
    assert_eq!(full(5, vec![(0.0, 1.0); 4]).len(), 1296);
    assert_eq!(independent(10, vec![(0.0, 1.0); 120]).len(), 1320);
    assert_eq!(independent(10, vec![(0.0, 1.0); 30]).len(), 330);
}

#[test]
fn first_order_full_by_hand() {
    // c = (0,0), (0,1), (1,0), (1,1) at u = (0.25, 0.5): cos 0, cos π/2, cos π/4, cos 3π/4.
    // The second input is declared on [-1, 1] so x = 0 scales to 0.5.
    let b = full(1, vec![(0.0, 1.0), (-1.0, 1.0)]);
    let h = std::f64::consts::FRAC_1_SQRT_2;
    let want = [1.0, 0.0, h, -h];
    close(&b.eval(&[0.25, 0.0]), &want, 1e-15);
    close(&b.eval_direct(&[0.25, 0.0]), &want, 1e-15);
}

#[test]
fn second_order_full_by_hand() {
    // u = (1/3, 1/2): φ_c = cos(π(c1/3 + c2/2)), c1 slow, c2 fast.
    let b = full(2, vec![(0.0, 3.0), (0.0, 1.0)]);
    let want = [
        1.0,                      // (0,0)
        0.0,                      // (0,1): cos π/2
        -1.0,                     // (0,2): cos π
        0.5,                      // (1,0): cos π/3
        (5.0 * PI_F / 6.0).cos(), // (1,1): cos 5π/6 = -√3/2
        (4.0 * PI_F / 3.0).cos(), // (1,2): cos 4π/3 = -1/2
        -0.5,                     // (2,0): cos 2π/3
        (7.0 * PI_F / 6.0).cos(), // (2,1): cos 7π/6 = -√3/2
        (5.0 * PI_F / 3.0).cos(), // (2,2): cos 5π/3 = 1/2
    ];
    assert!((want[4] + 3f64.sqrt() / 2.0).abs() < 1e-15);
    close(&b.eval(&[1.0, 0.5]), &want, 1e-14);
    close(&b.eval_direct(&[1.0, 0.5]), &want, 1e-14);
}

const PI_F: f64 = std::f64::consts::PI;

#[test]
fn independent_by_hand_and_clamped() {
    // u = (0.5, 1/3); blocks: [1, cos π/2, cos π], [1, cos π/3, cos 2π/3].
    let b = independent(2, vec![(0.0, 1.0), (0.0, 3.0)]);
    let want = [1.0, 0.0, -1.0, 1.0, 0.5, -0.5];
    close(&b.eval(&[0.5, 1.0]), &want, 1e-15);
    close(&b.eval_direct(&[0.5, 1.0]), &want, 1e-15);
    // Outside the bounds: clamped to 0 and 1.
    close(
        &b.eval(&[-7.0, 99.0]),
        &[1.0, 1.0, 1.0, 1.0, -1.0, 1.0],
        1e-15,
    );
}

#[test]
fn enumeration_is_lexicographic_last_variable_fastest() {
    let b = full(1, vec![(0.0, 1.0); 3]);
    let all: Vec<Vec<u32>> = (0..b.len()).map(|i| b.coefficients(i)).collect();
    assert_eq!(all[0], vec![0, 0, 0]);
    assert_eq!(all[1], vec![0, 0, 1]);
    assert_eq!(all[2], vec![0, 1, 0]);
    assert_eq!(all[4], vec![1, 0, 0]);
    assert_eq!(all[7], vec![1, 1, 1]);
    let ind = independent(2, vec![(0.0, 1.0); 2]);
    let all: Vec<Vec<u32>> = (0..ind.len()).map(|i| ind.coefficients(i)).collect();
    assert_eq!(
        all,
        vec![
            vec![0, 0],
            vec![1, 0],
            vec![2, 0],
            vec![0, 0],
            vec![0, 1],
            vec![0, 2]
        ]
    );
}

#[test]
fn step_sizes_by_hand() {
    let b = full(2, vec![(0.0, 1.0); 2]);
    let a = 0.01;
    // index 0 = (0,0) → α; 4 = (1,1) → α/√2; 7 = (2,1) → α/√5; 2 = (0,2) → α/2.
    assert_eq!(b.step_size(a, 0), a);
    assert!((b.step_size(a, 4) - a / 2f64.sqrt()).abs() < 1e-18);
    assert!((b.step_size(a, 7) - a / 5f64.sqrt()).abs() < 1e-18);
    assert!((b.step_size(a, 2) - a / 2.0).abs() < 1e-18);
    let ind = independent(3, vec![(0.0, 1.0); 2]);
    let s = ind.step_sizes(1.0);
    assert_eq!(s, vec![1.0, 1.0, 0.5, 1.0 / 3.0, 1.0, 1.0, 0.5, 1.0 / 3.0]);
}

#[test]
fn rejects_bad_bounds_and_sizes() {
    let spec = FourierSpec {
        order: 4,
        kind: FourierKind::Full,
    };
    assert!(matches!(
        FourierBasis::new(spec, vec![(0.0, 1.0), (2.0, 1.0)]),
        Err(LearnError::Bounds { index: 1, .. })
    ));
    assert!(matches!(
        FourierBasis::new(spec, vec![(0.0, f64::NAN)]),
        Err(LearnError::Bounds { index: 0, .. })
    ));
    assert!(matches!(
        FourierBasis::new(spec, vec![(0.0, 1.0); 40]),
        Err(LearnError::BasisTooLarge { .. })
    ));
    let ind = FourierSpec {
        order: 3,
        kind: FourierKind::Independent,
    };
    assert!(matches!(
        FourierBasis::new(ind, vec![]),
        Err(LearnError::EmptyBasis { .. })
    ));
    // Full basis over no inputs is the constant alone.
    let c = FourierBasis::new(spec, vec![]).unwrap();
    assert_eq!(c.eval(&[]), vec![1.0]);
}

#[test]
fn fast_matches_direct_on_random_inputs() {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
    let shapes = [
        (4u32, 4usize),
        (3, 4),
        (5, 4),
        (2, 6),
        (7, 3),
        (1, 10),
        (9, 2),
        (4, 1),
    ];
    for (order, m) in shapes {
        let bounds: Vec<(f64, f64)> = (0..m).map(|j| (-(j as f64) - 1.0, 2.0)).collect();
        let b = full(order, bounds.clone());
        let ind = independent(order, bounds);
        let mut scratch = Vec::new();
        let mut fast = vec![0.0; b.len()];
        for _ in 0..50 {
            let x: Vec<f64> = (0..m)
                .map(|j| rng.random_range(-(j as f64) - 1.5..2.5))
                .collect();
            b.eval_into(&x, &mut fast, &mut scratch);
            close(&fast, &b.eval_direct(&x), 1e-12);
            close(&ind.eval(&x), &ind.eval_direct(&x), 1e-12);
        }
    }
}

proptest! {
    #[test]
    fn features_bounded_constant_one_and_fast_equals_direct(
        x in proptest::collection::vec(-0.5f64..1.5, 1..5),
        order in 0u32..6,
    ) {
        let b = full(order, vec![(0.0, 1.0); x.len()]);
        let f = b.eval(&x);
        prop_assert_eq!(f[0], 1.0);
        for (i, (&v, &d)) in f.iter().zip(&b.eval_direct(&x)).enumerate() {
            prop_assert!(v.abs() <= 1.0 + 1e-12, "feature {} = {}", i, v);
            prop_assert!((v - d).abs() <= 1e-12, "feature {}: fast {} direct {}", i, v, d);
        }
        let ind = independent(order, vec![(0.0, 1.0); x.len()]);
        let g = ind.eval(&x);
        let per = order as usize + 1;
        for (i, &v) in g.iter().enumerate() {
            prop_assert!(v.abs() <= 1.0 + 1e-12);
            if i % per == 0 { prop_assert_eq!(v, 1.0); }
        }
    }

    #[test]
    fn enumeration_index_round_trips(order in 0u32..5, m in 1usize..5, seed in 0usize..10_000) {
        let b = full(order, vec![(0.0, 1.0); m]);
        let i = seed % b.len();
        let c = b.coefficients(i);
        let per = order as usize + 1;
        let back = c.iter().fold(0usize, |acc, &k| acc * per + k as usize);
        prop_assert_eq!(back, i);
        if i + 1 < b.len() {
            prop_assert!(c < b.coefficients(i + 1), "lexicographic order");
        }
        let norm = c.iter().map(|&k| f64::from(k * k)).sum::<f64>().sqrt();
        prop_assert_eq!(b.coefficient_norm(i), norm);
    }
}
