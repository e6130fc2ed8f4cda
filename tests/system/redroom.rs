//! The Red Room over the bus: a `sim redroom` process driven by the innate controllers through
//! `RemoteEnv` gives, for the same seed, the in-process episode to the bit; a malformed action
//! is refused with a reason and the simulator keeps serving.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::time::Duration;

use skillbus_bus::env::RemoteEnv;
use skillbus_bus::msg::Action;
use skillbus_bus::{Env, EnvError, Name};
use skillbus_controllers::{RobotView, run_sequence};
use skillbus_sim::redroom::{self, RedRoom, RedRoomOptions};

use crate::support::{Hub, WAIT};

#[test]
fn the_controllers_over_the_bus_replay_the_in_process_episode_to_the_bit() {
    let hub = Hub::new("redroom");
    let name = Name::new("env", "redroom").unwrap();
    let mut sim = hub.spawn(
        "sim",
        &[
            "sim", "redroom", "--task", "1", "--name", "redroom", "--seed", "3",
        ],
    );
    sim.wait_for_line("serving the Red Room", WAIT);
    let mut remote = RemoteEnv::connect(&hub.bus, &name, WAIT, Duration::from_secs(5)).unwrap();
    let view = RobotView::from_spec(remote.spec()).unwrap();
    let targets: Vec<String> = ["button", "handle", "switch"].map(String::from).to_vec();

    // A malformed action is refused with its reason, and nothing is applied.
    let start = remote.reset(Some(21)).unwrap();
    // (The bounds are the simulator's check: its refusal comes back as the remote's reason.)
    match remote.step(&Action::Continuous(vec![0.5, 0.0, 0.0, 0.0, 0.0])) {
        Err(e @ (EnvError::InvalidAction(_) | EnvError::Transport(_))) => {
            let why = e.to_string();
            assert!(
                why.contains("wheel.left = 0.5 is outside [-0.2, 0.2]"),
                "{why}"
            );
        }
        other => panic!("expected a refusal, got {other:?}"),
    }
    match remote.step(&Action::Continuous(vec![0.0, f64::NAN, 0.0, 0.0, 0.0])) {
        Err(EnvError::InvalidAction(why)) => assert!(why.contains("non-finite"), "{why}"),
        other => panic!("expected a refusal, got {other:?}"),
    }
    let over_bus = run_sequence(&mut remote, &view, &targets, start.state.clone(), 0.1).unwrap();
    assert!(
        over_bus.solved,
        "failure over the bus: {:?}",
        over_bus.failure
    );

    let mut local = RedRoom::new(
        redroom::builtin("task1").unwrap(),
        RedRoomOptions {
            seed: 3,
            ..RedRoomOptions::default()
        },
    );
    assert_eq!(remote.spec(), local.spec());
    let obs = local.reset(Some(21)).unwrap();
    assert_eq!(obs.state, start.state);
    let in_process = run_sequence(&mut local, &view, &targets, obs.state, 0.1).unwrap();
    assert_eq!(over_bus.steps.len(), in_process.steps.len());
    for (a, b) in over_bus.steps.iter().zip(&in_process.steps) {
        assert_eq!(a.transition, b.transition, "step {}", a.transition.t);
        assert_eq!(a.controller, b.controller);
    }
    // Still serving: a new episode starts.
    assert_eq!(remote.reset(Some(22)).unwrap().episode, 1);
}
