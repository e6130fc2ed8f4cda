//! `skillbus demo pinball`: planner demonstrations written as CBOR trajectories, a step CSV, a
//! summary CSV and figures, the same bytes for the same seed.

use std::path::Path;
use std::time::Duration;

use skillbus_bus::codec;
use skillbus_bus::msg::Trajectory;

use crate::support::Proc;

fn run_demo(name: &str, out: &Path, seed: &str) -> Proc {
    let args: Vec<String> = [
        "demo",
        "pinball",
        "--config",
        "hard-two",
        "--per-start",
        "1",
        "--seed",
        seed,
        "--blocks",
        "10",
        "--population",
        "24",
        "--iterations",
        "2",
        "--max-steps",
        "500",
        "--out",
    ]
    .iter()
    .map(|s| s.to_string())
    .chain([out.display().to_string()])
    .collect();
    let mut p = Proc::spawn(name, &args, &[]);
    assert!(
        p.wait_exit(Duration::from_secs(180)).success(),
        "{}",
        p.seen.join("\n")
    );
    p
}

#[test]
fn demo_pinball_writes_trajectories_csv_and_figures_deterministically() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("demos");
    let p = run_demo("demo", &out, "3");
    let mut rows = 0;
    for (start, xy) in [(0, [0.055, 0.95]), (1, [0.945, 0.95])] {
        let bytes = std::fs::read(out.join(format!("demo-s{start}-0.cbor"))).unwrap();
        let t: Trajectory = codec::decode_unchecked(&bytes).unwrap();
        t.validate().unwrap();
        assert_eq!(t.states[0], vec![xy[0], xy[1], 0.0, 0.0]);
        assert!(t.terminal, "start {start} reached the goal");
        assert_eq!(t.rewards.last(), Some(&10_000.0));
        rows += t.states.len();
    }
    let steps = std::fs::read_to_string(out.join("trajectories.csv")).unwrap();
    let mut lines = steps.lines();
    assert_eq!(lines.next(), Some("episode,t,x,y,xdot,ydot,action,reward"));
    assert_eq!(steps.lines().count(), 1 + rows);
    assert!(
        steps
            .lines()
            .nth(1)
            .unwrap()
            .starts_with("0,0,0.055,0.95,0,0,")
    );
    let summary = std::fs::read_to_string(out.join("demos.csv")).unwrap();
    assert_eq!(summary.lines().count(), 3, "{summary}");
    assert!(
        summary.lines().skip(1).all(|l| l.contains(",true,")),
        "{summary}"
    );
    for fig in ["demos.png", "pair-1.png"] {
        assert!(out.join(fig).metadata().unwrap().len() > 1000, "{fig}");
    }
    assert!(p.seen.iter().any(|l| l.contains("2 demonstrations in")));

    // The same seed writes the same trajectories; another seed other ones.
    let again = dir.path().join("again");
    run_demo("demo-again", &again, "3");
    let other = dir.path().join("other");
    run_demo("demo-other", &other, "4");
    let read = |d: &Path| std::fs::read(d.join("demo-s1-0.cbor")).unwrap();
    assert_eq!(read(&out), read(&again));
    assert_ne!(read(&out), read(&other));
    assert_eq!(
        steps,
        std::fs::read_to_string(again.join("trajectories.csv")).unwrap()
    );
}

#[test]
fn demo_pinball_rejects_an_unknown_table() {
    let dir = tempfile::tempdir().unwrap();
    let args: Vec<String> = ["demo", "pinball", "--config", "no-such-table", "--out"]
        .iter()
        .map(|s| s.to_string())
        .chain([dir.path().display().to_string()])
        .collect();
    let mut p = Proc::spawn("demo-bad", &args, &[]);
    assert!(!p.wait_exit(Duration::from_secs(60)).success());
    assert!(
        p.seen.iter().any(|l| l.contains("no-such-table")),
        "{:?}",
        p.seen
    );
}
