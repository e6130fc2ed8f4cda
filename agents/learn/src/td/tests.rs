//! Hand-computed steps of TD control: δ, per-feature α, trace decay, SMDP discounting, the
//! terminal update, and Watkins's trace cut.

use super::*;
use crate::error::LearnError;

fn learner(cfg: TdConfig) -> TdControl {
    TdControl::new(2, vec![1.0, 0.5], 1.0, cfg, 7).unwrap()
}

fn close(a: &[f64], b: &[f64]) {
    for (x, y) in a.iter().zip(b) {
        assert!((x - y).abs() < 1e-12, "{a:?} vs {b:?}");
    }
}

#[test]
fn sarsa_steps_by_hand() {
    // α = 0.5 with scales (1, 0.5): α_i = (0.5, 0.25). γ = 0.9, λ = 0.5.
    let mut t = learner(TdConfig::sarsa(0.5, 0.9, 0.5, 0.0));
    t.next_features_mut().copy_from_slice(&[1.0, 1.0]);
    assert_eq!(t.begin(Some(&[true, false])).unwrap(), 0);
    close(&t.traces(0), &[0.5, 0.25]);

    // r = 1 into φ = (1, 0), next action 1: δ = 1 + 0.9·0 − 0 = 1.
    t.next_features_mut().copy_from_slice(&[1.0, 0.0]);
    assert_eq!(
        t.step(1.0, 1, false, Some(&[false, true])).unwrap(),
        Some(1)
    );
    close(t.q().weights(0), &[0.5, 0.25]);
    close(&t.traces(0), &[0.225, 0.1125]); // decayed by γλ = 0.45
    close(&t.traces(1), &[0.5, 0.0]);

    // An option lasting τ = 2 with discounted reward 0 into φ = (0, 1), next action 0:
    // Q(s', 0) = 0.25, δ = 0 + γ²·0.25 − Q(s, 1) = 0.81·0.25 = 0.2025.
    t.next_features_mut().copy_from_slice(&[0.0, 1.0]);
    assert_eq!(
        t.step(0.0, 2, false, Some(&[true, false])).unwrap(),
        Some(0)
    );
    let d = 0.2025;
    let w0 = [0.5 + d * 0.225, 0.25 + d * 0.1125];
    close(t.q().weights(0), &w0);
    close(t.q().weights(1), &[d * 0.5, 0.0]);
    // Traces decay by (γλ)^2 = 0.2025, then φ(s') scaled by α_i is added to action 0.
    let e0 = [0.2025 * 0.225, 0.2025 * 0.1125 + 0.25];
    close(&t.traces(0), &e0);
    close(&t.traces(1), &[0.2025 * 0.5, 0.0]);

    // Terminal with r = 2: δ = 2 − Q(s, 0) = 2 − w0·(0, 1).
    let delta = 2.0 - w0[1];
    assert_eq!(t.step(2.0, 1, true, None).unwrap(), None);
    close(
        t.q().weights(0),
        &[w0[0] + delta * e0[0], w0[1] + delta * e0[1]],
    );
    close(t.q().weights(1), &[d * 0.5 + delta * 0.2025 * 0.5, 0.0]);
    assert!(matches!(
        t.step(0.0, 1, false, None),
        Err(LearnError::NotStarted)
    ));
}

#[test]
fn watkins_uses_the_max_and_cuts_after_exploring() {
    let mut t = learner(TdConfig::watkins(0.5, 1.0, 1.0, 0.0));
    // Make Q(·, 1) = 10 on feature 0 so action 1 is greedy where φ_0 = 1.
    t.q_mut().weights_mut(1)[0] = 10.0;
    t.next_features_mut().copy_from_slice(&[1.0, 0.0]);
    assert_eq!(t.begin(Some(&[true, false])).unwrap(), 0);
    // Next state φ = (1, 0); only action 0 allowed → greedy among allowed, target Q(s',0) = 0.
    t.next_features_mut().copy_from_slice(&[1.0, 0.0]);
    assert_eq!(
        t.step(-1.0, 1, false, Some(&[true, false])).unwrap(),
        Some(0)
    );
    // δ = −1 + 0 − 0: w0 = (−0.5, 0).
    close(t.q().weights(0), &[-0.5, 0.0]);
    // With every action allowed and ε = 1, exploratory non-greedy choices cut the traces.
    t.set_epsilon(1.0).unwrap();
    let mut cuts = 0;
    for _ in 0..50 {
        t.next_features_mut().copy_from_slice(&[1.0, 0.0]);
        let a = t.step(0.0, 1, false, None).unwrap().unwrap();
        let other = 1 - a;
        let vals = t.values().to_vec();
        if vals[a] < vals[other] {
            cuts += 1;
            assert!(
                t.traces(other).iter().all(|&e| e == 0.0),
                "cut after exploring"
            );
        }
    }
    assert!(cuts > 0);
}

#[test]
fn target_uses_the_next_action_for_sarsa_and_the_max_for_q() {
    // One feature, φ = 1 everywhere, α = 1, γ = 1, λ = 0, ε = 1 (random next actions);
    // Q(·, 0) = 1, Q(·, 1) = 5. From (s, 0) with r = 0: Sarsa moves w_0 to Q(s', a'),
    // Watkins to max Q(s', ·) = 5 whatever a' is.
    for method in [Method::Sarsa, Method::WatkinsQ] {
        for seed in 0..20 {
            let cfg = TdConfig {
                method,
                ..TdConfig::sarsa(1.0, 1.0, 0.0, 1.0)
            };
            let mut t = TdControl::new(2, vec![1.0], 1.0, cfg, seed).unwrap();
            t.q_mut().weights_mut(0)[0] = 1.0;
            t.q_mut().weights_mut(1)[0] = 5.0;
            t.next_features_mut()[0] = 1.0;
            t.begin(Some(&[true, false])).unwrap();
            t.next_features_mut()[0] = 1.0;
            let next = t.step(0.0, 1, false, None).unwrap().unwrap();
            let want = match method {
                Method::Sarsa => [1.0, 5.0][next],
                Method::WatkinsQ => 5.0,
            };
            assert_eq!(t.q().weights(0)[0], want, "{method:?}, next action {next}");
        }
    }
}

#[test]
fn refuses_bad_input() {
    let mut t = learner(TdConfig::sarsa(0.1, 1.0, 0.0, 0.0));
    t.next_features_mut().copy_from_slice(&[f64::NAN, 0.0]);
    assert!(matches!(t.begin(None), Err(LearnError::NonFinite { .. })));
    t.next_features_mut().copy_from_slice(&[1.0, 0.0]);
    assert!(matches!(
        t.begin(Some(&[true])),
        Err(LearnError::Dimension { .. })
    ));
    assert!(matches!(
        t.begin(Some(&[false, false])),
        Err(LearnError::NoActionAvailable)
    ));
    t.begin(None).unwrap();
    assert!(matches!(
        t.step(f64::INFINITY, 1, false, None),
        Err(LearnError::NonFinite { .. })
    ));
    assert!(matches!(
        t.step(0.0, 0, false, None),
        Err(LearnError::Parameter { .. })
    ));
    assert!(TdControl::new(2, vec![], 1.0, TdConfig::sarsa(0.1, 1.0, 0.0, 0.0), 0).is_err());
}

#[test]
fn added_action_starts_at_its_given_value() {
    let mut t = learner(TdConfig::sarsa(0.1, 1.0, 0.9, 0.0));
    let a = t.add_action(&[3.5, 0.0]).unwrap();
    assert_eq!(a, 2);
    t.next_features_mut().copy_from_slice(&[1.0, -0.3]);
    assert_eq!(t.begin(None).unwrap(), 2);
    assert_eq!(t.values()[2], 3.5);
}

/// Textbook linear Sarsa(λ) (Sutton & Barto 1998, Fig. 8.8) with explicit, unscaled traces and
/// per-feature step sizes applied at update time, for comparison with the fused kernel.
struct Reference {
    w: Vec<Vec<f64>>,
    e: Vec<Vec<f64>>,
    alpha: Vec<f64>,
    gamma: f64,
    lambda: f64,
    kind: TraceKind,
    a: usize,
    phi: Vec<f64>,
}

impl Reference {
    fn visit(&mut self, a: usize, phi: &[f64]) {
        for (e, &p) in self.e[a].iter_mut().zip(phi) {
            match self.kind {
                TraceKind::Accumulating => *e += p,
                TraceKind::Replacing if p != 0.0 => *e = p,
                TraceKind::Replacing => {}
            }
        }
        self.a = a;
        self.phi = phi.to_vec();
    }

    fn q(&self, a: usize, phi: &[f64]) -> f64 {
        self.w[a].iter().zip(phi).map(|(w, p)| w * p).sum()
    }

    fn step(&mut self, r: f64, tau: u32, next: Option<(usize, &[f64])>) {
        let target = next.map_or(0.0, |(a, p)| self.gamma.powi(tau as i32) * self.q(a, p));
        let delta = r + target - self.q(self.a, &self.phi.clone());
        for (w, e) in self.w.iter_mut().zip(&self.e) {
            for ((wi, ei), ai) in w.iter_mut().zip(e).zip(&self.alpha) {
                *wi += ai * delta * ei;
            }
        }
        let d = (self.gamma * self.lambda).powi(tau as i32);
        for e in &mut self.e {
            for ei in e.iter_mut() {
                *ei *= d;
            }
        }
        if let Some((a, p)) = next {
            self.visit(a, p);
        }
    }
}

proptest::proptest! {
    #[test]
    fn fused_kernel_matches_textbook_sarsa_lambda(
        steps in proptest::collection::vec(
            (0usize..3, proptest::collection::vec(-1.0f64..1.0, 4), -2.0f64..2.0, 1u32..4, proptest::bool::weighted(0.1)),
            1..40,
        ),
        lambda in 0.0f64..1.0,
        replacing in proptest::bool::ANY,
        sparse in proptest::bool::ANY,
    ) {
        let kind = if replacing { TraceKind::Replacing } else { TraceKind::Accumulating };
        let scales = vec![1.0, 0.5, 0.25, 1.0 / 3.0];
        let cfg = TdConfig::sarsa(0.3, 0.95, lambda, 0.0).with_traces(kind);
        let mut t = TdControl::new(3, scales.clone(), 1.0, cfg, 0).unwrap();
        let mut r = Reference {
            w: vec![vec![0.0; 4]; 3],
            e: vec![vec![0.0; 4]; 3],
            alpha: scales.iter().map(|s| 0.3 * s).collect(),
            gamma: 0.95,
            lambda,
            kind,
            a: 0,
            phi: vec![],
        };
        let mask = |a: usize| -> Vec<bool> { (0..3).map(|b| b == a).collect() };
        let feats = |mut p: Vec<f64>| { if sparse { p[1] = 0.0; p[3] = 0.0; } p };
        let (a0, p0, ..) = steps[0].clone();
        let p0 = feats(p0);
        t.next_features_mut().copy_from_slice(&p0);
        proptest::prop_assert_eq!(t.begin(Some(&mask(a0))).unwrap(), a0);
        r.visit(a0, &p0);
        for (a, p, rew, tau, end) in steps.into_iter().skip(1) {
            let p = feats(p);
            if end {
                t.step(rew, tau, true, None).unwrap();
                r.step(rew, tau, None);
            } else {
                t.next_features_mut().copy_from_slice(&p);
                proptest::prop_assert_eq!(t.step(rew, tau, false, Some(&mask(a))).unwrap(), Some(a));
                r.step(rew, tau, Some((a, &p)));
                let cached = t.current_value().unwrap();
                proptest::prop_assert!((cached - r.q(a, &p)).abs() < 1e-9);
            }
            for b in 0..3 {
                for i in 0..4 {
                    let (got, want) = (t.q().weights(b)[i], r.w[b][i]);
                    proptest::prop_assert!((got - want).abs() <= 1e-9 * want.abs().max(1.0), "w[{}][{}] {} vs {}", b, i, got, want);
                    if !end {
                        let e = t.traces(b)[i] / r.alpha[i];
                        proptest::prop_assert!((e - r.e[b][i]).abs() <= 1e-9 * r.e[b][i].abs().max(1.0));
                    }
                }
            }
            if end {
                t.next_features_mut().copy_from_slice(&p);
                proptest::prop_assert_eq!(t.begin(Some(&mask(a))).unwrap(), a);
                r.e = vec![vec![0.0; 4]; 3];
                r.visit(a, &p);
            }
        }
    }
}

#[test]
fn long_runs_through_scale_renormalisation_match_the_textbook() {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(4);
    let scales = vec![1.0, 0.5, 0.25, 1.0 / 3.0];
    let cfg = TdConfig::sarsa(0.01, 0.95, 0.9, 0.0);
    let mut t = TdControl::new(3, scales.clone(), 1.0, cfg, 0).unwrap();
    let mut r = Reference {
        w: vec![vec![0.0; 4]; 3],
        e: vec![vec![0.0; 4]; 3],
        alpha: scales.iter().map(|s| 0.01 * s).collect(),
        gamma: 0.95,
        lambda: 0.9,
        kind: TraceKind::Accumulating,
        a: 0,
        phi: vec![],
    };
    let mask = |a: usize| -> Vec<bool> { (0..3).map(|b| b == a).collect() };
    let feats = |rng: &mut rand_chacha::ChaCha8Rng| -> Vec<f64> {
        (0..4).map(|_| rng.random_range(-1.0..1.0)).collect()
    };
    let p = feats(&mut rng);
    t.next_features_mut().copy_from_slice(&p);
    t.begin(Some(&mask(0))).unwrap();
    r.visit(0, &p);
    // (γλ)^τ = 0.855 per step: the shared scale passes 1e-100 every ~1500 steps.
    for k in 0..5000 {
        // Action 2 is taken rarely, so its block decays for long stretches.
        let a = if k % 700 == 0 { 2 } else { k % 2 };
        let p = feats(&mut rng);
        let reward = rng.random_range(-1.0..1.0);
        t.next_features_mut().copy_from_slice(&p);
        t.step(reward, 1, false, Some(&mask(a))).unwrap();
        r.step(reward, 1, Some((a, &p)));
    }
    for b in 0..3 {
        for i in 0..4 {
            let (got, want) = (t.q().weights(b)[i], r.w[b][i]);
            assert!(
                (got - want).abs() <= 1e-9 * want.abs().max(1.0),
                "w[{b}][{i}] {got} vs {want}"
            );
            let e = t.traces(b)[i] / r.alpha[i];
            assert!(
                (e - r.e[b][i]).abs() <= 1e-9 * r.e[b][i].abs().max(1e-300),
                "e[{b}][{i}]"
            );
        }
    }
}

#[test]
fn a_normalised_step_moves_the_value_at_s_a_fraction_kappa_of_the_way() {
    // α = 0.01 with scales (1, 0.5): Σ α_i φ_i² at φ = (1, 1) is 0.015.
    let mut t = learner(TdConfig::sarsa(0.01, 1.0, 0.0, 0.0));
    t.next_features_mut().copy_from_slice(&[1.0, 1.0]);
    assert_eq!(t.begin(Some(&[true, false])).unwrap(), 0);
    t.next_features_mut().copy_from_slice(&[0.0, 1.0]);
    t.normalize_next(0.5);
    // r = 10 over τ = 3 into φ = (0, 1), next action 1 (Q = 0): δ = 10, halfway is 5.
    assert_eq!(
        t.step(10.0, 3, false, Some(&[false, true])).unwrap(),
        Some(1)
    );
    let q = |t: &TdControl, a: usize, phi: &[f64]| t.q().value(a, phi);
    assert!((q(&t, 0, &[1.0, 1.0]) - 5.0).abs() < 1e-12);
    // Only that one update: the next moves by α again (δ = 1 at φ = (0, 1): Σ α_i φ_i² = 0.005).
    assert_eq!(t.step(1.0, 1, true, None).unwrap(), None);
    assert!((q(&t, 1, &[0.0, 1.0]) - 0.005).abs() < 1e-12);
}
