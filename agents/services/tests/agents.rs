//! The bus agents in process over a loopback bus: the random and flat agents drive a served
//! Pinball, report every episode and publish the same on `metrics/{agent}/episodes`; the flat
//! agent's returns equal the in-process learner's with the same seed; a missing environment is
//! named.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::time::Duration;

use skillbus_bus::Name;
use skillbus_bus::env::{serve_env, serve_envs};
use skillbus_bus::msg::EpisodeStat;
use skillbus_learn::{FlatConfig, FlatLearner};
use skillbus_services::agent::{AgentError, FlatRun, RandomRun, Remote, run_seed};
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
        slot: None,
        retry_for: Duration::ZERO,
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
        runs: 1,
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

#[test]
fn flat_runs_on_the_slots_of_a_vector_env_learn_as_in_process() {
    let (server, client) = skillbus_test_support::loopback_pair("agent-flat-runs");
    let envs = (0..4).map(|_| pinball()).collect();
    let served = serve_envs(&server, &Name::new("env", "pinball").unwrap(), envs).unwrap();
    let agent = Name::new("agent", "flat-runs").unwrap();
    let published = collect::<EpisodeStat>(&server, client.keys().episodes(&agent));
    client.settle(Duration::from_secs(2));
    let learner = FlatConfig {
        max_steps: 150,
        ..FlatConfig::pinball()
    };
    let run = FlatRun {
        remote: Remote {
            slot: Some(1),
            ..remote()
        },
        episodes: 3,
        learner,
        seed: 5,
        agent: "flat-runs".into(),
        runs: 3,
    };
    let mut got = std::collections::BTreeMap::new();
    run.run(&client, |d| {
        got.entry(d.run).or_insert_with(Vec::new).push(d.report.ret)
    })
    .unwrap();
    assert_eq!(got.len(), 3);
    for (r, returns) in &got {
        let seed = run_seed(5, u64::from(*r));
        let mut env = pinball();
        let spec = skillbus_bus::Env::spec(&env).clone();
        let mut local = FlatLearner::new(&spec, learner, seed).unwrap();
        let expected: Vec<f64> = (0..3)
            .map(|e| local.episode(&mut env, Some(seed + e)).unwrap().ret)
            .collect();
        assert_eq!(returns, &expected, "run {r}");
    }
    let stats = published.wait_until("9 episodes", Duration::from_secs(10), |s| s.len() == 9);
    let runs: std::collections::BTreeSet<u32> = stats.iter().map(|s| s.run).collect();
    assert_eq!(runs, [0, 1, 2].into());
    // Three learners stepping at once shared batches.
    let s = served.stats();
    let calls = s.steps.load(std::sync::atomic::Ordering::Relaxed)
        + s.resets.load(std::sync::atomic::Ordering::Relaxed);
    let batches = s.batches.load(std::sync::atomic::Ordering::Relaxed);
    assert!(batches < calls, "{batches} batches for {calls} calls");
    // A single learner on a vector env must name its slot.
    let e = FlatRun {
        runs: 1,
        ..run.clone()
    };
    let e = FlatRun {
        remote: Remote {
            slot: None,
            ..remote()
        },
        ..e
    }
    .run(&client, |_| {})
    .unwrap_err();
    let why = format!("{e}: {}", std::error::Error::source(&e).unwrap());
    assert!(why.contains("serves 4 environments"), "{why}");
}
