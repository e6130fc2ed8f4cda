//! Golden parity: replaying the recorded actions reproduces every recorded state.
//!
//! `tests/fixtures/pinball-golden/{java,rlpy}_simple_seed1.csv` hold five episodes of seeded random
//! actions on the simple table, capped at 1000 steps, one row per reset (`action = -1`) and per
//! step: `ep,t,action,reward,terminal,x,y,xdot,ydot`. The RLPy file is shorter because its third
//! episode reaches the goal at step 412 and ends there (terminal), while every Java episode runs
//! into the cap.

// A test crate: failing loudly is the point.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use skillbus_sim::pinball::{Pinball, PinballConfig, PinballOptions, Rules};
use skillbus_wire::Env;
use skillbus_wire::msg::Action;

struct Row {
    ep: u64,
    t: u64,
    action: i64,
    reward: f64,
    terminal: bool,
    state: [f64; 4],
}

fn rows(path: &str) -> Vec<Row> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("ep,t,action,reward,terminal,x,y,xdot,ydot")
    );
    lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            assert_eq!(f.len(), 9, "{l}");
            let num = |i: usize| f[i].parse::<f64>().unwrap();
            Row {
                ep: f[0].parse().unwrap(),
                t: f[1].parse().unwrap(),
                action: f[2].parse().unwrap(),
                reward: num(3),
                terminal: f[4] == "1",
                state: [num(5), num(6), num(7), num(8)],
            }
        })
        .collect()
}

/// Replays a golden file; returns (max abs state error, episodes, terminal episodes).
fn replay(path: &str, rules: Rules) -> (f64, usize, usize) {
    let config = PinballConfig::builtin("simple").unwrap();
    let mut env = Pinball::new(
        config,
        PinballOptions {
            rules,
            seed: 1,
            max_steps: Some(1000),
        },
    );
    let mut max_err = 0.0_f64;
    let (mut episodes, mut terminals) = (0, 0);
    let mut err = |got: &[f64], want: &[f64; 4], row: &Row| {
        for (g, w) in got.iter().zip(want) {
            let e = (g - w).abs();
            assert!(
                e <= 1e-12,
                "{path}: ep {} t {}: got {got:?}, want {want:?}",
                row.ep,
                row.t
            );
            max_err = max_err.max(e);
        }
    };
    for row in rows(path) {
        if row.action < 0 {
            let obs = env.reset(None).unwrap();
            assert_eq!(obs.episode, row.ep);
            assert_eq!(row.t, 0);
            err(&obs.state, &row.state, &row);
            episodes += 1;
        } else {
            let tr = env.step(&Action::Discrete(row.action as u32)).unwrap();
            assert_eq!((tr.episode, tr.t + 1), (row.ep, row.t), "{path}");
            assert_eq!(tr.reward, row.reward, "{path}: ep {} t {}", row.ep, row.t);
            assert_eq!(
                tr.terminal, row.terminal,
                "{path}: ep {} t {}",
                row.ep, row.t
            );
            assert_eq!(
                tr.truncated,
                !row.terminal && row.t == 1000,
                "{path}: ep {} t {}",
                row.ep,
                row.t
            );
            err(&tr.next_state, &row.state, &row);
            terminals += usize::from(tr.terminal);
        }
    }
    (max_err, episodes, terminals)
}

fn golden(name: &str) -> String {
    skillbus_fixtures::pinball_golden(name)
        .display()
        .to_string()
}

fn check(name: &str, rules: Rules, terminals_expected: usize) {
    let (max_err, episodes, terminals) = replay(&golden(name), rules);
    println!(
        "{name}: {episodes} episodes, {terminals} reached the goal, max |state error| = {max_err:e}"
    );
    assert_eq!((episodes, terminals), (5, terminals_expected));
    // The numerics reproduce NumPy's roundings exactly (glibc's sin/cos included), so on Linux
    // the replay is bit for bit.
    if cfg!(target_os = "linux") {
        assert_eq!(max_err, 0.0, "{name}: not bit-exact");
    }
}

#[test]
fn java_golden_replays_exactly() {
    check("java_simple_seed1.csv", Rules::Java, 0);
}

#[test]
fn rlpy_golden_replays_exactly() {
    check("rlpy_simple_seed1.csv", Rules::Rlpy, 1);
}
