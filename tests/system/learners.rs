//! Learners as processes: `skillbus agent flat` against a simulator process publishes its
//! episodes on the bus; `skillbus experiment pinball-flat`/`pinball-chaining` write CSVs and
//! figures; `skillbus experiment pinball-cst` segments and merges the demonstration pairs.

use std::sync::mpsc;
use std::time::Duration;

use skillbus_bus::Name;
use skillbus_bus::endpoints::Update;
use skillbus_bus::msg::EpisodeStat;

use crate::support::{Hub, Proc, WAIT};

#[test]
fn flat_agent_learns_over_the_bus_and_publishes_episodes() {
    let hub = Hub::new("flat-agent");
    let (tx, stats) = mpsc::channel();
    let agent = Name::new("agent", "flat-test").unwrap();
    let _sub = hub
        .bus
        .subscribe::<EpisodeStat, _>(hub.bus.keys().episodes(&agent), move |u| {
            if let Update::Put { value, .. } = u {
                let _ = tx.send(value);
            }
        })
        .unwrap();
    let mut sim = hub.spawn(
        "sim",
        &["sim", "pinball", "--config", "simple", "--name", "pb"],
    );
    sim.wait_for_line("serving Pinball", WAIT);
    let mut flat = hub.spawn(
        "flat",
        &[
            "agent",
            "flat",
            "--env",
            "pb",
            "--episodes",
            "3",
            "--max-steps",
            "200",
            "--agent",
            "flat-test",
        ],
    );
    assert!(
        flat.wait_exit(Duration::from_secs(60)).success(),
        "{}",
        flat.seen.join("\n")
    );
    let got: Vec<EpisodeStat> = (0..3).map(|_| stats.recv_timeout(WAIT).unwrap()).collect();
    assert_eq!(got.iter().map(|s| s.episode).collect::<Vec<_>>(), [0, 1, 2]);
    assert!(
        got.iter()
            .all(|s| s.agent == "flat-test" && s.steps > 0 && s.steps <= 200)
    );
}

#[test]
fn pinball_flat_experiment_writes_csv_and_figures() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("flat");
    let args: Vec<String> = [
        "experiment",
        "pinball-flat",
        "--runs",
        "2",
        "--episodes",
        "3",
        "--max-steps",
        "300",
        "--quiet",
        "--out",
    ]
    .iter()
    .map(|s| s.to_string())
    .chain([out.display().to_string()])
    .collect();
    let mut p = Proc::spawn("experiment", &args, &[]);
    assert!(
        p.wait_exit(Duration::from_secs(120)).success(),
        "{}",
        p.seen.join("\n")
    );
    let summary = std::fs::read_to_string(out.join("summary.csv")).unwrap();
    assert_eq!(summary.lines().count(), 1 + 3, "{summary}");
    assert!(summary.starts_with("condition,episode,n,mean,sd,ci95"));
    let episodes = std::fs::read_to_string(out.join("flat.csv")).unwrap();
    assert_eq!(episodes.lines().count(), 1 + 2 * 3);
    for fig in ["learning-curves.png", "learning-curves.svg"] {
        assert!(out.join(fig).metadata().unwrap().len() > 1000, "{fig}");
    }
    assert!(
        p.seen
            .iter()
            .any(|l| l.contains("mean return, episodes 1-3")),
        "{:?}",
        p.seen
    );

    // Reproducing one run alone gives that run's rows exactly.
    let mut args1 = args.clone();
    args1.extend(["--run".into(), "1".into()]);
    let mut p1 = Proc::spawn("experiment-run1", &args1, &[]);
    assert!(
        p1.wait_exit(Duration::from_secs(120)).success(),
        "{}",
        p1.seen.join("\n")
    );
    let alone = std::fs::read_to_string(out.join("run-1").join("flat.csv")).unwrap();
    let from_all: Vec<&str> = episodes
        .lines()
        .filter(|l| l.starts_with("flat,1,"))
        .collect();
    let from_alone: Vec<&str> = alone.lines().skip(1).collect();
    assert_eq!(from_alone, from_all);
}

#[test]
fn pinball_chaining_experiment_writes_three_conditions_tests_and_figures() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("chain");
    let args: Vec<String> = [
        "experiment",
        "pinball-chaining",
        "--runs",
        "2",
        "--episodes",
        "4",
        "--prelearn",
        "4",
        "--max-steps",
        "1500",
        "--gestation",
        "1",
        "--quiet",
        "--out",
    ]
    .iter()
    .map(|s| s.to_string())
    .chain([out.display().to_string()])
    .collect();
    let mut p = Proc::spawn("experiment-chaining", &args, &[]);
    assert!(
        p.wait_exit(Duration::from_secs(300)).success(),
        "{}",
        p.seen.join("\n")
    );
    for (condition, runs) in [("flat", 2), ("chaining", 2), ("given", 2)] {
        let csv = std::fs::read_to_string(out.join(format!("{condition}.csv"))).unwrap();
        assert_eq!(csv.lines().count(), 1 + runs * 4, "{condition}: {csv}");
    }
    let summary = std::fs::read_to_string(out.join("summary.csv")).unwrap();
    assert_eq!(summary.lines().count(), 1 + 3 * 4, "{summary}");
    let tests = std::fs::read_to_string(out.join("tests.csv")).unwrap();
    assert!(tests.starts_with("window,a,b,"), "{tests}");
    for fig in ["learning-curves.png", "trajectory.png"] {
        assert!(out.join(fig).metadata().unwrap().len() > 1000, "{fig}");
    }
    assert!(
        p.seen.iter().any(|l| l.starts_with("wall time")),
        "{:?}",
        p.seen
    );
}

#[test]
fn pinball_cst_segments_and_merges_demonstration_pairs() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("cst");
    let demos = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/results/pinball-demos");
    let args: Vec<String> = [
        "experiment",
        "pinball-cst",
        "--config",
        "hard-two",
        "--pairs",
        "2",
    ]
    .iter()
    .map(|s| s.to_string())
    .chain(["--demos".into(), demos.display().to_string()])
    .chain(["--out".into(), out.display().to_string()])
    .collect();
    let mut p = Proc::spawn("experiment-cst", &args, &[]);
    assert!(
        p.wait_exit(Duration::from_secs(300)).success(),
        "{}",
        p.seen.join("\n")
    );
    for k in 1..=2 {
        let tree = std::fs::read_to_string(out.join(format!("tree-{k}.csv"))).unwrap();
        let nodes = tree.lines().count() - 1;
        assert!(nodes >= 1, "{tree}");
        let segs = std::fs::read_to_string(out.join(format!("segments-{k}.csv"))).unwrap();
        // Per trajectory: segments tile its steps in order, each in a node of the tree, and
        // there are few of them (not one per step).
        let mut next = [0usize; 2];
        let mut count = [0usize; 2];
        for line in segs.lines().skip(1) {
            let f: Vec<&str> = line.split(',').collect();
            let (c, start, end): (usize, usize, usize) = (
                f[1].parse().unwrap(),
                f[4].parse().unwrap(),
                f[5].parse().unwrap(),
            );
            assert_eq!(start, next[c], "{segs}");
            assert!(end > start, "{segs}");
            assert!(f[8].parse::<usize>().unwrap() < nodes, "{segs}");
            next[c] = end;
            count[c] += 1;
        }
        assert!(next.iter().all(|&n| n > 100), "{segs}");
        assert!(count.iter().all(|&n| (1..10).contains(&n)), "{segs}");
        let mut figs = vec![format!("segments-{k}.png"), format!("skills-{k}.png")];
        figs.extend((0..nodes).map(|n| format!("initiation-{k}-{n}.png")));
        for fig in figs {
            assert!(out.join(&fig).metadata().unwrap().len() > 1000, "{fig}");
        }
    }
    assert!(out.join("trees.csv").exists());
}
