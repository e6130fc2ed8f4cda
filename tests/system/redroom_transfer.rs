//! Skill acquisition and transfer across processes (seed §6.2): `skillbus up
//! examples/redroom.toml` runs two simulators, the library, the CST service and three robot
//! agents; the robot learns task 1, its demonstrations become skills in the store, and with
//! them task 2 is first completed sooner than with innate controllers only. Every figure
//! equals run 0 of the in-process experiment with the same seed.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::time::Duration;

use skillbus_experiments::studies::redroom::{RedRoomStudy, seed_cst_params};
use skillbus_library::Store;
use skillbus_library::params::{Filter, Page};
use skillbus_sim::redroom;

use crate::support::Hub;

/// Minutes per episode of `process`'s `learn` lines, and its first-completion line's minutes.
fn agent_lines(seen: &[String], process: &str) -> (Vec<String>, Option<String>) {
    let prefix = format!("{process} |");
    let ours: Vec<&str> = seen
        .iter()
        .filter_map(|l| l.trim_start().strip_prefix(&prefix))
        .map(str::trim)
        .collect();
    let minutes = ours
        .iter()
        .filter_map(|l| {
            let f: Vec<&str> = l.split_whitespace().collect();
            (f.get(1) == Some(&"learn")).then(|| f[2].to_owned())
        })
        .collect();
    let first = ours.iter().find_map(|l| {
        l.strip_prefix("first completion after ")
            .and_then(|r| r.split_whitespace().next())
            .map(str::to_owned)
    });
    (minutes, first)
}

#[test]
fn the_robot_acquires_skills_over_the_bus_and_transfers_them_as_in_process() {
    let hub = Hub::new("redroom-transfer");
    let dir = tempfile::tempdir().unwrap();
    let manifest = dir.path().join("redroom.toml");
    std::fs::copy(
        concat!(env!("CARGO_MANIFEST_DIR"), "/examples/redroom.toml"),
        &manifest,
    )
    .unwrap();
    let mut up = hub.spawn("up", &["up", manifest.to_str().unwrap()]);
    let status = up.wait_exit(Duration::from_secs(900));
    let out = up.seen.join("\n");
    assert!(status.success(), "{out}");

    // The same run in process: the manifest's seeds are run 0 of `--seed 1`.
    let study = RedRoomStudy {
        task1: redroom::builtin("task1").unwrap(),
        task2: redroom::builtin("task2").unwrap(),
        runs: 2,
        episodes: 10,
        demos: 5,
        seed: 1,
        cst: seed_cst_params(),
        threads: 1,
    };
    let local = study.run_one(0).unwrap();
    let two = |m: f64| format!("{m:.2}");

    let (learned, _) = agent_lines(&up.seen, "learner");
    let want: Vec<String> = local.task1_minutes.iter().map(|&m| two(m)).collect();
    assert_eq!(learned, want, "task 1 minutes per episode\n{out}");
    let (_, innate) = agent_lines(&up.seen, "innate");
    let (_, transfer) = agent_lines(&up.seen, "transfer");
    assert_eq!(innate, Some(two(local.task2_innate)), "{out}");
    assert_eq!(transfer, Some(two(local.task2_skills)), "{out}");
    // The speed-up of seed Fig. 6.6.
    assert!(local.task2_skills < 0.8 * local.task2_innate, "{local:?}");

    // The store holds every skill of the tree; the manipulation ones carry the in-process
    // splines, to the bit, and the object type they act on.
    let store = Store::open(&dir.path().join("redroom-library.db")).unwrap();
    let reader = store.reader().unwrap();
    let all = reader.list(&Filter::default(), &Page::default()).unwrap();
    assert_eq!(all.skills.len(), local.library.len(), "{out}");
    let defs: Vec<_> = all.skills.into_iter().map(|r| r.skill).collect();
    let stored = skillbus_planner::transferable(&defs, None);
    assert_eq!(stored, local.skills);
    assert!(!stored.is_empty());
    for def in &defs {
        let manipulation = def.tags.iter().any(|t| t == "manipulation");
        let navigation = def.tags.iter().any(|t| t == "navigation");
        assert!(manipulation != navigation, "{:?}", def.tags);
        if manipulation {
            assert!(def.abstraction.name.starts_with("endpoint-"), "{}", def.id);
            assert!(def.tags.iter().any(|t| t.starts_with("object:")));
            assert!(def.replay.is_some());
        }
        assert_eq!(def.env, "redroom-task1");
        assert!(def.id.starts_with("robot-n"), "{}", def.id);
    }
}
