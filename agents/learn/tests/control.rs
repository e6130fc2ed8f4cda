//! Sarsa(λ), Watkins's Q(λ) and SMDP updates on a corridor MDP with a known optimal value,
//! using one-hot (tabular-equivalent) features.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use skillbus_learn::td::{SmdpReturn, smdp_target};
use skillbus_learn::{Agent, Indicator, Method, TdConfig, TraceKind};

/// States 0..N; action 0 moves left (clamped at 0), 1 moves right; reaching N−1 ends the
/// episode. Every step costs −1.
const N: usize = 6;
const GAMMA: f64 = 0.9;

fn step(s: usize, a: usize) -> (f64, usize, bool) {
    let next = if a == 1 { s + 1 } else { s.saturating_sub(1) };
    (-1.0, next, next == N - 1)
}

/// V*(s) = −Σ_{k<d} γ^k with d = N−1−s steps to the goal.
fn v_star(s: usize) -> f64 {
    let d = (N - 1 - s) as i32;
    -(1.0 - GAMMA.powi(d)) / (1.0 - GAMMA)
}

fn q_star(s: usize, a: usize) -> f64 {
    let (r, next, done) = step(s, a);
    r + if done { 0.0 } else { GAMMA * v_star(next) }
}

fn run_episode(agent: &mut Agent<Indicator>, start: usize) -> usize {
    let mut s = start;
    let mut a = agent.begin(&[s as f64]).unwrap();
    for t in 1..=500 {
        let (r, next, done) = step(s, a);
        match agent.step(r, &[next as f64], done).unwrap() {
            None => return t,
            Some(n) => {
                a = n;
                s = next;
            }
        }
    }
    500
}

fn agent(cfg: TdConfig, seed: u64) -> Agent<Indicator> {
    Agent::new(Indicator::new(N).unwrap(), 2, cfg, seed).unwrap()
}

#[test]
fn sarsa_lambda_converges_to_the_optimal_value() {
    for traces in [TraceKind::Accumulating, TraceKind::Replacing] {
        for lambda in [0.0, 0.5, 0.9] {
            let cfg = TdConfig::sarsa(0.1, GAMMA, lambda, 0.1).with_traces(traces);
            let mut ag = agent(cfg, 3);
            for e in 0..3000 {
                run_episode(&mut ag, e % (N - 1));
            }
            // Then on-policy with the greedy policy: Sarsa's fixed point is Q^π* = Q* on the
            // actions that policy takes.
            ag.control_mut().set_epsilon(0.0).unwrap();
            for e in 0..500 {
                run_episode(&mut ag, e % (N - 1));
            }
            for s in 0..N - 1 {
                let q = ag.values(&[s as f64]).unwrap();
                assert!(q[1] > q[0], "{traces:?} λ={lambda}: greedy at {s}: {q:?}");
                assert!(
                    (q[1] - q_star(s, 1)).abs() < 1e-3,
                    "{traces:?} λ={lambda}: Q({s}, right) = {} vs {}",
                    q[1],
                    q_star(s, 1)
                );
            }
            assert_eq!(run_episode(&mut ag, 0), N - 1);
        }
    }
}

#[test]
fn watkins_q_lambda_learns_q_star_while_exploring() {
    for traces in [TraceKind::Accumulating, TraceKind::Replacing] {
        for lambda in [0.0, 0.8] {
            let cfg = TdConfig::watkins(0.1, GAMMA, lambda, 0.3).with_traces(traces);
            let mut ag = agent(cfg, 5);
            for e in 0..4000 {
                run_episode(&mut ag, e % (N - 1));
            }
            assert_eq!(ag.control().config().method, Method::WatkinsQ);
            for s in 0..N - 1 {
                let q = ag.values(&[s as f64]).unwrap();
                for (a, &qa) in q.iter().enumerate() {
                    assert!(
                        (qa - q_star(s, a)).abs() < 1e-3,
                        "{traces:?} λ={lambda}: Q({s}, {a}) = {qa} vs {}",
                        q_star(s, a)
                    );
                }
            }
        }
    }
}

/// A macro action "right twice" (τ = 2, reward −1 − γ) next to the primitives: SMDP
/// Q-learning (eq. 2.14) must value it at −(1 + γ) + γ² V*(s + 2).
#[test]
fn smdp_updates_value_a_temporally_extended_action() {
    let cfg = TdConfig::watkins(0.1, GAMMA, 0.0, 0.3);
    let mut ag = agent(cfg, 9);
    assert_eq!(ag.add_action(0.0).unwrap(), 2);
    for e in 0..4000 {
        let mut s = e % (N - 1);
        let mut a = ag.begin(&[s as f64]).unwrap();
        loop {
            let (reward, tau, next, done) = if a == 2 {
                let mut ret = SmdpReturn::new(GAMMA);
                let mut cur = s;
                let mut done = false;
                for _ in 0..2 {
                    let (r, n, d) = step(cur, 1);
                    ret.add(r);
                    cur = n;
                    if d {
                        done = true;
                        break;
                    }
                }
                (ret.reward(), ret.duration(), cur, done)
            } else {
                let (r, n, d) = step(s, a);
                (r, 1, n, d)
            };
            match ag
                .step_smdp(reward, tau, &[next as f64], done, None)
                .unwrap()
            {
                None => break,
                Some(n) => {
                    a = n;
                    s = next;
                }
            }
        }
    }
    for s in 0..N - 1 {
        let q = ag.values(&[s as f64]).unwrap();
        let want = if s + 1 == N - 1 {
            smdp_target(-1.0, GAMMA, 1, None) // the goal after one step ends the macro
        } else if s + 2 == N - 1 {
            smdp_target(-1.0 - GAMMA, GAMMA, 2, None)
        } else {
            smdp_target(-1.0 - GAMMA, GAMMA, 2, Some(v_star(s + 2)))
        };
        assert!(
            (q[2] - want).abs() < 1e-3,
            "Q({s}, macro) = {} vs {want}",
            q[2]
        );
        assert!((q[1] - q_star(s, 1)).abs() < 1e-3);
    }
}

#[test]
fn runs_are_reproducible_from_the_seed() {
    let cfg = TdConfig::sarsa(0.1, GAMMA, 0.9, 0.2);
    let mut a = agent(cfg, 77);
    let mut b = agent(cfg, 77);
    let la: Vec<usize> = (0..50).map(|_| run_episode(&mut a, 0)).collect();
    let lb: Vec<usize> = (0..50).map(|_| run_episode(&mut b, 0)).collect();
    assert_eq!(la, lb);
    assert_eq!(a.q(), b.q());
}
