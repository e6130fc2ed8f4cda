//! Learners as processes: `skillbus agent flat` and `agent playroom` against simulator processes
//! publish their episodes on the bus; every `skillbus experiment …` writes its CSVs and figures
//! (pinball-flat, pinball-chaining, abstraction-accuracy/-confidence, playroom-skill, playroom,
//! and pinball-cst, which segments and merges the demonstration pairs).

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

/// A pinball-chaining experiment small enough for a test: 2 runs of 4 episodes (and 4 to
/// pre-learn the given options), episodes capped at 1500 steps, gestation 1.
const SMALL_CHAINING: [&str; 10] = [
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
];

#[test]
fn pinball_chaining_experiment_writes_three_conditions_tests_and_figures() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("chain");
    let args = experiment_args("pinball-chaining", &SMALL_CHAINING, &out);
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
    // The last ten episodes are all four here.
    compare_reproduces(&out, "chaining", "flat", "1-4", &tests);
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
fn given_config_reaches_the_given_agents_only() {
    let dir = tempfile::tempdir().unwrap();
    let given = dir.path().join("given.toml");
    std::fs::write(&given, "[task]\nepsilon = 1.0\n").unwrap();
    let run = |name: &str, extra: &[&str]| {
        let out = dir.path().join(name);
        let conditions = ["--conditions", "chaining,given"];
        let args = experiment_args(
            "pinball-chaining",
            &[&SMALL_CHAINING[..], &conditions, extra].concat(),
            &out,
        );
        let mut p = Proc::spawn(name, &args, &[]);
        assert!(
            p.wait_exit(Duration::from_secs(300)).success(),
            "{}",
            p.seen.join("\n")
        );
        let read = |c: &str| std::fs::read_to_string(out.join(format!("{c}.csv"))).unwrap();
        (read("chaining"), read("given"))
    };
    let (chaining, given_default) = run("same", &[]);
    let path = given.display().to_string();
    let (chaining_again, given_random) = run("given-random", &["--given-config", &path]);
    assert_eq!(chaining, chaining_again);
    assert_ne!(given_default, given_random);
}

/// `skillbus compare` on the per-episode CSVs of conditions `a` and `b` in `out` writes, for
/// `window`, the same row as the experiment's own `tests` (the text of its `tests.csv`).
fn compare_reproduces(out: &std::path::Path, a: &str, b: &str, window: &str, tests: &str) {
    let again = out.join("again.csv");
    let args: Vec<String> = ["compare", "--windows", window, "--out"]
        .iter()
        .map(|s| s.to_string())
        .chain(
            [
                again.clone(),
                out.join(format!("{a}.csv")),
                out.join(format!("{b}.csv")),
            ]
            .map(|p| p.display().to_string()),
        )
        .collect();
    let mut c = Proc::spawn("compare", &args, &[]);
    assert!(
        c.wait_exit(Duration::from_secs(60)).success(),
        "{}",
        c.seen.join("\n")
    );
    let row = std::fs::read_to_string(&again).unwrap();
    let row = row.lines().nth(1).unwrap().to_owned();
    assert!(row.starts_with(&format!("{window},{a},{b},2,2,")), "{row}");
    assert!(tests.lines().any(|l| l == row), "{row} not in\n{tests}");
}

fn experiment_args(name: &str, extra: &[&str], out: &std::path::Path) -> Vec<String> {
    ["experiment", name, "--quiet", "--out"]
        .iter()
        .map(|s| s.to_string())
        .chain([out.display().to_string()])
        .chain(extra.iter().map(|s| s.to_string()))
        .collect()
}

/// Checks `accuracy.csv`: the header, `rows` rows of 16 fields, fractions that are
/// correct/runs inside their Wilson interval, posteriors in [0, 1]; returns the rows' fields.
fn check_accuracy_csv(path: &std::path::Path, rows: usize, runs: usize) -> Vec<Vec<String>> {
    let csv = std::fs::read_to_string(path).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next().unwrap(),
        "condition,policy,rho,order,trajectories,runs,correct,fraction,lo95,hi95,\
         mean_correct_posterior,correct_posterior_ci95,mean_confidence,mean_samples,cut,\
         sample_count"
    );
    let fields: Vec<Vec<String>> = lines
        .map(|l| l.split(',').map(str::to_owned).collect())
        .collect();
    assert_eq!(fields.len(), rows, "{csv}");
    for f in &fields {
        assert_eq!(f.len(), 16, "{f:?}");
        assert_eq!(f[15], "kish", "the default sample count: {f:?}");
        let num = |i: usize| f[i].parse::<f64>().unwrap();
        assert_eq!(num(5), runs as f64, "{f:?}");
        assert_eq!(num(7), num(6) / num(5), "{f:?}");
        assert!(num(8) <= num(7) && num(7) <= num(9), "{f:?}");
        for i in [10, 12] {
            assert!((0.0..=1.0).contains(&num(i)), "{f:?}");
        }
        assert!(
            num(13) >= num(4),
            "at least one sample per trajectory: {f:?}"
        );
    }
    fields
}

#[test]
fn abstraction_accuracy_experiment_writes_curves_runs_and_figures() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("accuracy");
    let extra = [
        "--runs",
        "2",
        "--trajectories",
        "2",
        "--rhos",
        "1.0",
        "--orders",
        "1,2",
        "--max-steps",
        "30",
    ];
    let args = experiment_args("abstraction-accuracy", &extra, &out);
    let mut p = Proc::spawn("experiment-accuracy", &args, &[]);
    assert!(
        p.wait_exit(Duration::from_secs(300)).success(),
        "{}",
        p.seen.join("\n")
    );
    // Per policy: ρ = 1 at order 2, orders {1, 2} at ρ = 0.95.
    let names = ["rho1-o2", "rho0.95-o1", "rho0.95-o2"];
    let rows = check_accuracy_csv(&out.join("accuracy.csv"), 2 * 3 * 2, 2);
    let conditions: Vec<String> = ["optimal", "random"]
        .iter()
        .flat_map(|p| names.iter().map(move |n| format!("{p}-{n}")))
        .collect();
    for (i, c) in conditions.iter().enumerate() {
        for k in 0..2 {
            assert_eq!(&rows[2 * i + k][0], c);
            assert_eq!(rows[2 * i + k][4], (k + 1).to_string());
        }
    }
    let runs = std::fs::read_to_string(out.join("runs.csv")).unwrap();
    let runs: Vec<Vec<&str>> = runs
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(runs.len(), 6 * 2 * 2);
    for r in &runs {
        let steps: usize = r[5].parse().unwrap();
        let cut = r[6] == "1";
        if r[0].starts_with("optimal") {
            assert!(!cut && steps <= 42, "{r:?}");
        } else {
            assert!(steps <= 30 && (!cut || steps == 30), "{r:?}");
        }
        assert_eq!(
            r[8] == "1",
            r[7] == r[3],
            "correct = chosen is the target: {r:?}"
        );
    }
    // Every condition of a policy sees the same trajectories in run k (common random numbers).
    let lengths =
        |c: &str| -> Vec<&str> { runs.iter().filter(|r| r[0] == c).map(|r| r[5]).collect() };
    for p in ["optimal", "random"] {
        let first = lengths(&format!("{p}-{}", names[0]));
        for n in &names[1..] {
            assert_eq!(lengths(&format!("{p}-{n}")), first, "{p}-{n}");
        }
    }
    let choices = std::fs::read_to_string(out.join("choices.csv")).unwrap();
    assert!(choices.starts_with("condition,trajectories,abstraction,count\n"));
    let total: usize = choices
        .lines()
        .skip(1)
        .map(|l| l.rsplit(',').next().unwrap().parse::<usize>().unwrap())
        .sum();
    assert_eq!(total, 6 * 2 * 2, "one choice per condition, k and run");
    for p in ["optimal", "random"] {
        for sweep in ["rho", "order"] {
            let fig = out.join(format!("accuracy-{sweep}-{p}.png"));
            assert!(fig.metadata().unwrap().len() > 1000, "{}", fig.display());
        }
    }
    assert!(
        p.seen
            .iter()
            .any(|l| l.starts_with("fraction correct, k =")),
        "{:?}",
        p.seen
    );
}

#[test]
fn abstraction_confidence_experiment_writes_confidence_and_figure() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("confidence");
    let extra = [
        "--runs",
        "3",
        "--trajectories",
        "2",
        "--policies",
        "optimal",
    ];
    let args = experiment_args("abstraction-confidence", &extra, &out);
    let mut p = Proc::spawn("experiment-confidence", &args, &[]);
    assert!(
        p.wait_exit(Duration::from_secs(300)).success(),
        "{}",
        p.seen.join("\n")
    );
    let rows = check_accuracy_csv(&out.join("accuracy.csv"), 2, 3);
    assert!(rows.iter().all(|r| r[0] == "optimal-rho0.95-o2"));
    assert!(out.join("confidence.png").metadata().unwrap().len() > 1000);
    // Leaving out an option target's own abstraction is refused.
    let bad = experiment_args(
        "abstraction-confidence",
        &[
            "--runs",
            "1",
            "--trajectories",
            "1",
            "--exclude",
            "eye-ball",
        ],
        &out,
    );
    let mut p = Proc::spawn("experiment-confidence-bad", &bad, &[]);
    assert!(!p.wait_exit(Duration::from_secs(60)).success());
    assert!(
        p.seen.iter().any(|l| l.contains("cannot be left out")),
        "{:?}",
        p.seen
    );
}
#[test]
fn playroom_agent_learns_over_the_bus_and_publishes_episodes() {
    let hub = Hub::new("playroom-agent");
    let (tx, stats) = mpsc::channel();
    let agent = Name::new("agent", "playroom-test").unwrap();
    let _sub = hub
        .bus
        .subscribe::<EpisodeStat, _>(hub.bus.keys().episodes(&agent), move |u| {
            if let Update::Put { value, .. } = u {
                let _ = tx.send(value);
            }
        })
        .unwrap();
    let mut sim = hub.spawn("sim", &["sim", "playroom", "--name", "pr"]);
    sim.wait_for_line("serving", WAIT);
    let mut learner = hub.spawn(
        "playroom",
        &[
            "agent",
            "playroom",
            "--env",
            "pr",
            "--options",
            "select",
            "--episodes",
            "2",
            "--max-steps",
            "400",
            "--agent",
            "playroom-test",
        ],
    );
    assert!(
        learner.wait_exit(Duration::from_secs(120)).success(),
        "{}",
        learner.seen.join("\n")
    );
    let got: Vec<EpisodeStat> = (0..2).map(|_| stats.recv_timeout(WAIT).unwrap()).collect();
    assert_eq!(got.iter().map(|s| s.episode).collect::<Vec<_>>(), [0, 1]);
    assert!(
        got.iter()
            .all(|s| s.agent == "playroom-test" && s.steps > 0 && s.steps <= 400)
    );
}

#[test]
fn playroom_experiments_write_steps_curves_tests_and_switches() {
    let dir = tempfile::tempdir().unwrap();
    let runs = [
        (
            "playroom-skill",
            vec![
                "--max-steps",
                "300",
                "--samples",
                "3",
                "--sample-max-steps",
                "400",
            ],
            vec!["none", "given", "selection-optimal", "selection-random"],
        ),
        (
            "playroom",
            vec!["--max-steps", "300", "--option-max-steps", "100"],
            vec!["optimal", "given", "none", "selection"],
        ),
    ];
    for (experiment, extra, conditions) in runs {
        let out = dir.path().join(experiment);
        let args: Vec<String> = ["experiment", experiment, "--runs", "2", "--episodes", "3"]
            .iter()
            .chain(&extra)
            .map(|s| s.to_string())
            .chain(["--quiet".into(), "--out".into(), out.display().to_string()])
            .collect();
        let mut p = Proc::spawn(experiment, &args, &[]);
        assert!(
            p.wait_exit(Duration::from_secs(300)).success(),
            "{}",
            p.seen.join("\n")
        );
        for c in &conditions {
            let csv = std::fs::read_to_string(out.join(format!("{c}.csv"))).unwrap();
            assert_eq!(csv.lines().count(), 1 + 2 * 3, "{c}: {csv}");
        }
        let steps = std::fs::read_to_string(out.join("steps-summary.csv")).unwrap();
        assert_eq!(steps.lines().count(), 1 + conditions.len() * 3, "{steps}");
        // Every episode is capped at 300 steps.
        for line in steps.lines().skip(1) {
            let mean: f64 = line.split(',').nth(3).unwrap().parse().unwrap();
            assert!((1.0..=300.0).contains(&mean), "{line}");
        }
        let tests = std::fs::read_to_string(out.join("step-tests.csv")).unwrap();
        assert!(
            tests.starts_with("window,a,b,n_a,n_b,mean_steps_a"),
            "{tests}"
        );
        assert!(tests.lines().count() > 1, "{tests}");
        assert!(!out.join("tests.csv").exists(), "one name, one schema");
        for fig in ["steps.png", "learning-curves.png"] {
            assert!(out.join(fig).metadata().unwrap().len() > 1000, "{fig}");
        }
    }
    let switches = std::fs::read_to_string(dir.path().join("playroom/switches.csv")).unwrap();
    assert!(switches.starts_with("run,episode,option,from,to,correct"));
}

#[test]
fn pinball_cst_segments_and_merges_demonstration_pairs() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("cst");
    let demos = crate::support::fixtures::pinball_demos();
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

#[test]
fn pinball_cst_agents_experiment_writes_three_conditions_and_tests() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("cst-agents");
    let demos = crate::support::fixtures::pinball_demos();
    let extra = [
        "--config",
        "hard-two",
        "--preset",
        "second",
        "--pairs",
        "2",
        "--runs",
        "2",
        "--episodes",
        "2",
        "--prelearn",
        "2",
        "--max-steps",
        "400",
    ];
    let args: Vec<String> = experiment_args("pinball-cst-agents", &extra, &out)
        .into_iter()
        .chain(["--demos".into(), demos.display().to_string()])
        .collect();
    let mut p = Proc::spawn("experiment-cst-agents", &args, &[]);
    assert!(
        p.wait_exit(Duration::from_secs(300)).success(),
        "{}",
        p.seen.join("\n")
    );
    // Run k of the CST condition uses the tree of pair k mod 2: both trees are used, and
    // their options (ids cst1-n…, cst2-n…) are executed.
    let cst = std::fs::read_to_string(out.join("cst.csv")).unwrap();
    assert_eq!(cst.lines().count(), 1 + 2 * 2, "{cst}");
    for k in 1..=2 {
        assert!(cst.contains(&format!("cst{k}-n")), "tree {k} unused: {cst}");
    }
    for condition in ["chaining", "given"] {
        let csv = std::fs::read_to_string(out.join(format!("{condition}.csv"))).unwrap();
        assert_eq!(csv.lines().count(), 1 + 2 * 2, "{condition}: {csv}");
    }
    let summary = std::fs::read_to_string(out.join("summary.csv")).unwrap();
    assert_eq!(summary.lines().count(), 1 + 3 * 2, "{summary}");
    let tests = std::fs::read_to_string(out.join("tests.csv")).unwrap();
    assert!(tests.starts_with("window,a,b,"), "{tests}");
    compare_reproduces(&out, "cst", "chaining", "1-2", &tests);
    assert!(tests.contains("\n1-2,cst,chaining,2,2,"), "{tests}");
    assert!(out.join("learning-curves.png").metadata().unwrap().len() > 1000);
}
