//! The seed's experiments run in process as library calls (no spawned binary): small settings,
//! checked files and numbers, and the same result twice from the same seeds.
#![allow(clippy::unwrap_used)]

use skillbus_experiments::studies::cst_segment::SegmentSettings;
use skillbus_experiments::studies::pinball_cst::{DemoPairs, PinballCst};
use skillbus_experiments::studies::pinball_flat::PinballFlat;
use skillbus_experiments::{HarnessConfig, Progress, write_results};
use skillbus_learn::FlatConfig;
use skillbus_sim::pinball::{PinballConfig, Rules};

fn harness(runs: usize, episodes: usize) -> HarnessConfig {
    HarnessConfig::new(runs, episodes)
        .base_seed(1)
        .progress(Progress::Hidden)
}

#[test]
fn pinball_flat_runs_writes_and_repeats_itself() {
    let study = PinballFlat {
        table: PinballConfig::resolve("simple").unwrap(),
        rules: Rules::Java,
        learner: FlatConfig {
            max_steps: 200,
            ..FlatConfig::pinball()
        },
        harness: harness(2, 3),
    };
    let result = study.run().unwrap();
    assert_eq!(result.conditions.len(), 1);
    let runs = &result.conditions[0].runs;
    assert_eq!(runs.len(), 2);
    assert!(runs.iter().all(|r| r.episodes.len() == 3));
    assert!(
        runs.iter()
            .flat_map(|r| &r.episodes)
            .all(|e| e.steps <= 200)
    );
    let dir = tempfile::tempdir().unwrap();
    let files = write_results(&result, dir.path()).unwrap();
    for name in ["flat.csv", "summary.csv", "learning-curves.png"] {
        assert!(files.contains(&dir.path().join(name)), "{name}: {files:?}");
    }
    let again = study.run().unwrap();
    assert_eq!(again.conditions[0].rows(), result.conditions[0].rows());
}

#[test]
fn pinball_cst_segments_and_merges_the_fixture_pairs() {
    let dir = tempfile::tempdir().unwrap();
    let study = PinballCst {
        table: PinballConfig::resolve("hard-two").unwrap(),
        rules: Rules::Java,
        demos: DemoPairs {
            dir: skillbus_fixtures::pinball_demos(),
            pairs: 2,
        },
        settings: SegmentSettings {
            delta: 1000.0,
            seed: 1,
            ..SegmentSettings::default()
        },
        seed: 1,
        out: dir.path().to_owned(),
    };
    let mut trees = Vec::new();
    let files = study
        .run(&mut |r| trees.push((r.pair, r.tree.tree.nodes().len(), r.tree.tree.roots().len())))
        .unwrap();
    assert_eq!(trees.len(), 2);
    for (pair, skills, roots) in &trees {
        assert!((1..=6).contains(skills), "pair {pair}: {skills} skills");
        assert!(*roots >= 1 && roots <= skills, "pair {pair}: {roots} roots");
    }
    for name in [
        "segments.csv",
        "trees.csv",
        "segments-1.csv",
        "tree-2.csv",
        "skills-1.png",
    ] {
        assert!(files.contains(&dir.path().join(name)), "{name}: {files:?}");
    }
    let trees_csv = std::fs::read_to_string(dir.path().join("trees.csv")).unwrap();
    assert!(trees_csv.starts_with("pair,node,parent,model,segments,steps,members\n"));
    let nodes: usize = trees.iter().map(|t| t.1).sum();
    assert_eq!(trees_csv.lines().count(), 1 + nodes);
    // No demonstrations, no study.
    let none = PinballCst {
        demos: DemoPairs {
            dir: dir.path().join("nowhere"),
            pairs: 1,
        },
        ..study.clone()
    };
    let err = none.run(&mut |_| {}).unwrap_err().to_string();
    assert!(err.contains("nowhere"), "{err}");
}

#[test]
fn pinball_chaining_runs_three_conditions_and_writes_its_extras() {
    use skillbus_chaining::ChainingConfig;
    use skillbus_experiments::studies::pinball_chaining::{GivenOptions, PinballChaining, Which};
    let mut chaining = ChainingConfig::pinball();
    chaining.task.max_steps = 1500;
    chaining.tree.gestation = 1;
    let study = PinballChaining {
        table: PinballConfig::resolve("simple").unwrap(),
        rules: Rules::Java,
        chaining,
        given: chaining,
        prelearn: 4,
        given_options: GivenOptions::Converged,
        conditions: vec![Which::Flat, Which::Chaining, Which::Given],
        harness: harness(2, 4),
    };
    let mut outcome = study.run().unwrap();
    let names: Vec<&str> = outcome
        .result
        .conditions
        .iter()
        .map(|c| c.name.as_str())
        .collect();
    assert_eq!(names, ["flat", "chaining", "given"]);
    // Common random numbers: chaining is the flat learner until its first admission, and
    // prelearn = episodes reuses the chaining runs' options, so every run has its seed.
    assert_eq!(outcome.trees.len(), 2);
    assert_eq!(outcome.first_steps.len(), 2);
    let dir = tempfile::tempdir().unwrap();
    let (files, lines) = study.write_extras(&mut outcome, dir.path()).unwrap();
    for name in [
        "tests.csv",
        "first-episode.csv",
        "trees.csv",
        "given-first-steps.csv",
    ] {
        assert!(files.contains(&dir.path().join(name)), "{name}: {files:?}");
    }
    assert!(
        lines.iter().any(|l| l.starts_with("final trees:")),
        "{lines:?}"
    );
    let none = PinballChaining {
        conditions: vec![],
        ..study
    };
    assert!(
        none.run()
            .unwrap_err()
            .to_string()
            .contains("no conditions")
    );
}

#[test]
fn abstraction_accuracy_scores_every_condition_and_refuses_unknown_exclusions() {
    use skillbus_abstraction::SampleCount;
    use skillbus_experiments::studies::abstraction_selection::{
        AccuracyStudy, Selection, abstraction_accuracy,
    };
    use skillbus_sim::playroom::SamplePolicy;
    let dir = tempfile::tempdir().unwrap();
    let study = AccuracyStudy {
        common: Selection {
            runs: 2,
            trajectories: 2,
            seed: 1,
            threads: None,
            progress: Progress::Hidden,
            out: dir.path().to_owned(),
            policies: vec![SamplePolicy::Optimal],
            max_steps: 30,
            eta: skillbus_abstraction::DEFAULT_ETA,
            exclude: vec![],
            sample_counts: vec![SampleCount::default()],
        },
        rhos: vec![1.0],
        orders: vec![1, 2],
        rho: 0.95,
        order: 2,
    };
    let lines = abstraction_accuracy(&study).unwrap();
    assert!(
        lines.iter().any(|l| l.starts_with("fraction correct")),
        "{lines:?}"
    );
    let accuracy = std::fs::read_to_string(dir.path().join("accuracy.csv")).unwrap();
    // Three conditions (ρ 1 at order 2; orders 1 and 2 at ρ 0.95) × two trajectories.
    assert_eq!(accuracy.lines().count(), 1 + 3 * 2, "{accuracy}");
    let mut bad = study.clone();
    bad.common.exclude = vec!["no-such".into()];
    let err = abstraction_accuracy(&bad).unwrap_err().to_string();
    assert!(err.contains("no-such"), "{err}");
}

#[test]
fn playroom_skill_writes_steps_and_step_tests_not_tests_csv() {
    use skillbus_experiments::studies::playroom_skill::{
        PlayroomSkillStudy, Which, playroom_skill,
    };
    let dir = tempfile::tempdir().unwrap();
    let study = PlayroomSkillStudy {
        playroom: skillbus_playroom::PlayroomConfig::default(),
        target: "hand-ball".into(),
        max_steps: 300,
        samples: 3,
        sample_max_steps: 400,
        conditions: vec![Which::None, Which::Given, Which::SelectionOptimal],
        harness: harness(2, 3),
    };
    let (files, lines) = playroom_skill(&study, dir.path()).unwrap();
    for name in [
        "none.csv",
        "given.csv",
        "steps-summary.csv",
        "step-tests.csv",
    ] {
        assert!(files.contains(&dir.path().join(name)), "{name}: {files:?}");
    }
    assert!(!dir.path().join("tests.csv").exists());
    assert!(
        lines
            .iter()
            .any(|l| l.starts_with("given: learned in the correct abstraction in 2 of 2")),
        "{lines:?}"
    );
    let unknown = PlayroomSkillStudy {
        target: "no-such-target".into(),
        ..study
    };
    let err = playroom_skill(&unknown, dir.path())
        .unwrap_err()
        .to_string();
    assert!(err.contains("no-such-target"), "{err}");
}

#[test]
fn the_demonstrations_csv_reads_back_as_the_cbor_demonstrations() {
    use skillbus_experiments::trajectory_csv;
    let dir = skillbus_fixtures::pinball_demos();
    let text = std::fs::read_to_string(dir.join("trajectories.csv")).unwrap();
    let from_csv = trajectory_csv::parse(&text, "demos").unwrap();
    assert_eq!(from_csv.len(), 10);
    for (e, t) in from_csv.iter().enumerate() {
        // Episodes 2k and 2k + 1 are pair k: from start 0, then from start 1.
        let name = format!("demo-s{}-{}.cbor", e % 2, e / 2);
        let bytes = std::fs::read(dir.join(&name)).unwrap();
        let cbor: skillbus_wire::msg::Trajectory =
            skillbus_wire::codec::decode_unchecked(&bytes).unwrap();
        assert_eq!(
            t.states, cbor.states,
            "{name}: `t` must not be read as a state"
        );
        assert_eq!(t.actions, cbor.actions, "{name}");
        assert_eq!(t.rewards, cbor.rewards, "{name}");
    }
}

#[test]
fn redroom_demo_writes_the_trajectory_its_controllers_and_a_figure() {
    use skillbus_experiments::studies::redroom_demo::RedRoomDemo;
    use skillbus_wire::codec;
    use skillbus_wire::msg::Trajectory;
    let dir = tempfile::tempdir().unwrap();
    let demo = RedRoomDemo {
        room: skillbus_sim::redroom::builtin("task1").unwrap(),
        sequence: ["button", "handle", "switch"].map(String::from).to_vec(),
        seed: 4,
        noise: 1.0,
    };
    let out = demo.run(dir.path()).unwrap();
    assert!(out.run.solved, "{:?}", out.run.failure);
    assert!(
        out.seconds > 100.0 && out.seconds < 240.0,
        "{}",
        out.seconds
    );
    let bytes = std::fs::read(dir.path().join("trajectory.cbor")).unwrap();
    let t: Trajectory = codec::decode_unchecked(&bytes).unwrap();
    assert_eq!(t.actions.len(), out.run.steps.len());
    assert!(t.terminal);
    let csv = std::fs::read_to_string(dir.path().join("trajectory.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert!(header.starts_with("episode,t,x,y,heading"), "{header}");
    assert!(header.ends_with("reward,controller,modality"), "{header}");
    assert_eq!(csv.lines().count(), t.states.len() + 1);
    assert!(csv.contains("\"navigate(button)\",wheels"));
    let controllers = std::fs::read_to_string(dir.path().join("controllers.csv")).unwrap();
    assert!(controllers.starts_with("controller,modality,first_step,steps,seconds,outcome\n"));
    assert!(controllers.contains("\"endpoint(outwards, switch)\",endpoint,"));
    assert!(controllers.trim_end().ends_with("episode-over"));
    for f in ["redroom.png", "redroom.svg"] {
        assert!(
            std::fs::metadata(dir.path().join(f)).unwrap().len() > 1000,
            "{f}"
        );
    }
    // The same seed writes the same trajectory.
    let again = tempfile::tempdir().unwrap();
    demo.run(again.path()).unwrap();
    assert_eq!(
        bytes,
        std::fs::read(again.path().join("trajectory.cbor")).unwrap()
    );
}

#[test]
fn redroom_learns_task_1_segments_its_solutions_and_transfers_skills_to_task_2() {
    use skillbus_experiments::studies::redroom::{RedRoomStudy, seed_cst_params};
    use skillbus_experiments::studies::redroom_output::write;
    let study = RedRoomStudy {
        task1: skillbus_sim::redroom::builtin("task1").unwrap(),
        task2: skillbus_sim::redroom::builtin("task2").unwrap(),
        runs: 2,
        episodes: 6,
        demos: 2,
        seed: 3,
        cst: seed_cst_params(),
        threads: 2,
    };
    let result = study.run().unwrap();
    for run in &result.runs {
        assert!(
            run.task1_minutes[0] > 2.5 * run.task1_minutes[5],
            "{:?}",
            run.task1_minutes
        );
        // Manipulation skills for each object type of task 1, from the first demonstration.
        let mut kinds: Vec<&str> = run.skills.iter().map(|s| s.kind.as_str()).collect();
        kinds.dedup();
        for k in ["button", "handle", "switch"] {
            assert!(kinds.contains(&k), "{kinds:?}");
        }
        // Each demonstration: manipulation segments over the endpoint abstraction of the
        // object manipulated, in the solution's order; navigation over torso abstractions.
        for rows in &run.segmentations {
            let mut manipulated: Vec<&str> = rows
                .iter()
                .filter_map(|r| r.abstraction.strip_prefix("endpoint-"))
                .collect();
            manipulated.dedup();
            assert_eq!(manipulated, ["button", "handle", "switch"], "{rows:?}");
            assert!(
                rows.iter().any(|r| r.abstraction == "torso-entrance"),
                "{rows:?}"
            );
            for r in rows {
                let navigation = r.description.starts_with("navigate(");
                assert_eq!(navigation, r.abstraction.starts_with("torso-"), "{r:?}");
            }
        }
        assert!(
            run.task2_skills < 0.75 * run.task2_innate,
            "{} vs {}",
            run.task2_skills,
            run.task2_innate
        );
    }
    let dir = tempfile::tempdir().unwrap();
    let geometry = {
        use skillbus_wire::Env;
        skillbus_sim::redroom::RedRoom::new(study.task1.clone(), Default::default())
            .spec()
            .geometry
            .clone()
            .unwrap()
    };
    let (files, lines) = write(&result, geometry, dir.path()).unwrap();
    assert_eq!(files.len(), 12);
    let skills = std::fs::read_to_string(dir.path().join("skills.csv")).unwrap();
    assert!(
        skills
            .starts_with("run,demo,letter,abstraction,description,start,end\n0,0,a,torso-button,")
    );
    let test = std::fs::read_to_string(dir.path().join("task2-test.csv")).unwrap();
    assert!(test.contains(",false\n"), "{test}");
    assert!(
        lines
            .iter()
            .any(|l| l.starts_with("task 2, first completion: innate"))
    );
    // The same seeds give the same result.
    let again = study.run().unwrap();
    assert_eq!(again.runs[1].task1_minutes, result.runs[1].task1_minutes);
    assert_eq!(again.runs[1].task2_skills, result.runs[1].task2_skills);
}
