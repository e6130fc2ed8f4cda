//! The task agent learns the Red Room's first task from scratch (seed §6.2, Fig. 6.4): the
//! first episode several times longer than the last, near-optimal times within a few episodes;
//! and with skills bound by object type it completes task 2 sooner than with innate
//! controllers alone.
#![allow(clippy::unwrap_used)]

use skillbus_controllers::RobotView;
use skillbus_planner::{PlannerConfig, SplineSkill, TaskAction, TaskAgent};
use skillbus_sim::redroom::{self, RedRoom, RedRoomOptions};
use skillbus_wire::Env;

fn env(task: &str) -> RedRoom {
    RedRoom::new(
        redroom::builtin(task).unwrap(),
        RedRoomOptions {
            max_steps: Some(72_000),
            ..RedRoomOptions::default()
        },
    )
}

#[test]
fn task_1_is_learned_from_scratch() {
    let mut env = env("task1");
    let view = RobotView::from_spec(env.spec()).unwrap();
    let mut agent = TaskAgent::new(view, PlannerConfig::default(), &[], 0.1);
    let mut minutes = Vec::new();
    for e in 0..8u64 {
        let obs = env.reset(Some(100 + e)).unwrap();
        let ep = agent.run_episode(&mut env, obs.state, 5000).unwrap();
        assert!(ep.solved, "episode {e} not solved");
        minutes.push(ep.seconds(0.1) / 60.0);
    }
    let last = minutes[7];
    assert!(minutes[0] > 3.0 * last, "{minutes:?}");
    assert!(last < 4.0, "{minutes:?}");
    // Near-optimal (within 10 % of the last) from episode 5 at the latest.
    assert!(
        minutes[4..].iter().all(|m| *m < 1.1 * last.max(3.0)),
        "{minutes:?}"
    );
}

/// A push skill as a demonstration would give it: from in front of the object into it.
fn push(kind: &str) -> SplineSkill {
    SplineSkill::fit(
        &format!("push-{kind}"),
        kind,
        &[[0.36, 0.0, -0.2], [0.15, 0.0, 0.0], [0.04, 0.0, 0.0]],
        0.02,
    )
}

fn pull() -> SplineSkill {
    SplineSkill::fit(
        "pull-handle",
        "handle",
        &[[0.36, 0.0, -0.3], [0.15, 0.0, 0.0], [0.15, 0.0, -0.12]],
        0.02,
    )
}

fn first_completion(skills: &[SplineSkill]) -> (f64, Vec<String>) {
    let mut env = env("task2");
    let view = RobotView::from_spec(env.spec()).unwrap();
    let config = PlannerConfig {
        prefer_skills: !skills.is_empty(),
        ..PlannerConfig::default()
    };
    let mut agent = TaskAgent::new(view, config, skills, 0.1);
    let obs = env.reset(Some(9)).unwrap();
    let ep = agent.run_episode(&mut env, obs.state, 5000).unwrap();
    assert!(ep.solved);
    (
        ep.seconds(0.1) / 60.0,
        ep.decisions.iter().map(|d| d.name.clone()).collect(),
    )
}

#[test]
fn skills_bound_by_type_complete_task_2_sooner_and_innate_moves_stay_a_last_resort() {
    let skills = [push("button"), push("switch"), pull()];
    let (innate, _) = first_completion(&[]);
    let (with_skills, decisions) = first_completion(&skills);
    assert!(
        with_skills < 0.75 * innate,
        "{with_skills:.1} vs {innate:.1} min"
    );
    // The handle skill pulled task 2's lever, the push skill pressed both buttons.
    for used in [
        "skill(pull-handle on lever)",
        "skill(push-button on button)",
        "skill(push-button on button-2)",
        "skill(push-switch on switch)",
    ] {
        assert!(
            decisions.iter().any(|d| d == used),
            "{used} not in {decisions:?}"
        );
    }
    // No basic manipulation was needed.
    assert!(
        !decisions
            .iter()
            .any(|d| d.starts_with("endpoint(") && d != "endpoint(withdrawn)"),
        "{decisions:?}"
    );
    let _ = TaskAction::Navigate(0);
}
