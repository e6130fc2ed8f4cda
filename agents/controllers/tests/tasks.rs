//! The innate controllers solve the seed's two Red Room tasks in the right order, from random
//! starts, in simulated times like the seed's; a wrong order leaves the door shut.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use skillbus_controllers::{Failure, RobotView, SequenceRun, run_sequence};
use skillbus_sim::redroom::{self, RedRoom, RedRoomOptions};
use skillbus_wire::Env;

const DT: f64 = 0.1;

fn runs(task: &str, sequence: &str, seeds: std::ops::Range<u64>) -> (RedRoom, Vec<SequenceRun>) {
    let room = redroom::builtin(task).expect("built-in room");
    let mut env = RedRoom::new(room, RedRoomOptions::default());
    let view = RobotView::from_spec(env.spec()).expect("a Red Room spec");
    let targets: Vec<String> = sequence.split(',').map(str::to_owned).collect();
    let runs = seeds
        .map(|seed| {
            let obs = env.reset(Some(seed)).expect("reset");
            run_sequence(&mut env, &view, &targets, obs.state, DT).expect("steps")
        })
        .collect();
    (env, runs)
}

fn check_solves(task: &str, sequence: &str, times: (f64, f64)) {
    let (_, runs) = runs(task, sequence, 0..200);
    let solved: Vec<&SequenceRun> = runs.iter().filter(|r| r.solved).collect();
    let failures: Vec<_> = runs.iter().filter_map(|r| r.failure.clone()).collect();
    assert!(
        solved.len() >= 198,
        "{task}: {} of 200 solved; failures {failures:?}",
        solved.len()
    );
    let mean = solved.iter().map(|r| r.time(DT)).sum::<f64>() / solved.len() as f64;
    let (lo, hi) = solved
        .iter()
        .map(|r| r.time(DT))
        .fold((f64::INFINITY, 0.0f64), |(a, b), t| (a.min(t), b.max(t)));
    println!(
        "{task} `{sequence}`: {} of 200 solved, simulated time mean {mean:.1} s, range {lo:.1}–{hi:.1} s",
        solved.len()
    );
    assert!(
        mean > times.0 && mean < times.1,
        "{task}: mean time {mean:.1} s outside {times:?}"
    );
}

#[test]
fn task_1_optimal_sequence_solves_from_random_starts_in_about_three_minutes() {
    check_solves("task1", "button,handle,switch", (120.0, 240.0));
}

#[test]
fn task_2_optimal_sequence_solves_from_random_starts() {
    check_solves(
        "task2",
        "switch,button,entrance,lever,button-2",
        (150.0, 330.0),
    );
}

#[test]
fn handle_before_button_leaves_the_door_shut() {
    let (env, runs) = runs("task1", "handle,button,switch", 0..5);
    for run in &runs {
        assert!(!run.solved);
        let (controller, failure) = run.failure.clone().expect("a failure");
        assert_eq!(
            failure,
            Failure::NotVisible("switch".into()),
            "{controller}"
        );
    }
    let view = RobotView::from_spec(env.spec()).expect("spec");
    let last = &runs[4].steps.last().expect("steps").transition.next_state;
    assert_eq!(view.bit(last, "door.open"), Some(false));
    assert_eq!(view.bit(last, "handle"), Some(false));
    assert_eq!(view.bit(last, "button"), Some(true));
}

#[test]
fn task_2_without_the_switch_first_leaves_the_door_shut() {
    let (env, runs) = runs("task2", "button,entrance", 0..3);
    let view = RobotView::from_spec(env.spec()).expect("spec");
    for run in &runs {
        assert!(!run.solved);
        let last = &run.steps.last().expect("steps").transition.next_state;
        assert_eq!(view.bit(last, "door.open"), Some(false));
    }
}
