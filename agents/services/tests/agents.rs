//! The bus agents in process over a loopback bus: the random and flat agents drive a served
//! Pinball, report every episode and publish the same on `metrics/{agent}/episodes`; the flat
//! agent's returns equal the in-process learner's with the same seed; a missing environment is
//! named.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::time::Duration;

use skillbus_bus::Name;
use skillbus_bus::env::serve_env;
use skillbus_bus::msg::EpisodeStat;
use skillbus_learn::{FlatConfig, FlatLearner};
use skillbus_services::agent::{AgentError, FlatRun, RandomRun, Remote};
use skillbus_sim::pinball::{Pinball, PinballConfig, PinballOptions};
use skillbus_test_support::collect;

fn pinball() -> Pinball {
    Pinball::new(
        PinballConfig::resolve("simple").unwrap(),
        PinballOptions::default(),
    )
}

fn remote() -> Remote {
    Remote {
        env: "pinball".into(),
        wait: Duration::from_secs(20),
        timeout: Duration::from_secs(5),
    }
}

#[test]
fn the_random_agent_reports_and_publishes_every_episode() {
    let (server, client) = skillbus_test_support::loopback_pair("agent-random");
    let _served = serve_env(&server, &Name::new("env", "pinball").unwrap(), pinball()).unwrap();
    let agent = Name::new("agent", "random").unwrap();
    let published = collect::<EpisodeStat>(&server, client.keys().episodes(&agent));
    client.settle(Duration::from_secs(2));
    let run = RandomRun {
        remote: remote(),
        episodes: 3,
        max_steps: 50,
        seed: 7,
    };
    let mut reported = Vec::new();
    run.run(&client, |d| reported.push((d.episode, d.report.clone())))
        .unwrap();
    assert_eq!(reported.iter().map(|r| r.0).collect::<Vec<_>>(), [0, 1, 2]);
    assert!(
        reported
            .iter()
            .all(|(_, r)| r.steps <= 50 && r.end == "cap")
    );
    let stats = published.wait_until("3 episodes", Duration::from_secs(10), |s| s.len() == 3);
    for ((_, r), s) in reported.iter().zip(&stats) {
        assert_eq!((s.ret, s.steps), (r.ret, r.steps));
    }
}

#[test]
fn the_flat_agent_over_the_bus_learns_as_in_process() {
    let (server, client) = skillbus_test_support::loopback_pair("agent-flat");
    let _served = serve_env(&server, &Name::new("env", "pinball").unwrap(), pinball()).unwrap();
    client.settle(Duration::from_secs(2));
    let learner = FlatConfig {
        max_steps: 200,
        ..FlatConfig::pinball()
    };
    let run = FlatRun {
        remote: remote(),
        episodes: 2,
        learner,
        seed: 3,
        agent: "flat-test".into(),
    };
    let mut returns = Vec::new();
    run.run(&client, |d| returns.push(d.report.ret)).unwrap();
    let mut env = pinball();
    let spec = skillbus_bus::Env::spec(&env).clone();
    let mut local = FlatLearner::new(&spec, learner, 3).unwrap();
    let expected: Vec<f64> = (0..2)
        .map(|e| local.episode(&mut env, Some(3 + e)).unwrap().ret)
        .collect();
    assert_eq!(returns, expected);
}

#[test]
fn a_missing_environment_is_named() {
    let (_server, client) = skillbus_test_support::loopback_pair("agent-missing");
    let run = RandomRun {
        remote: Remote {
            wait: Duration::from_millis(300),
            ..remote()
        },
        episodes: 1,
        max_steps: 1,
        seed: 0,
    };
    let e = run.run(&client, |_| {}).unwrap_err();
    assert!(matches!(e, AgentError::Connect { .. }), "{e}");
    assert_eq!(e.to_string(), "connecting to environment pinball");
}
