//! A simulator process and a client process: the transitions over the bus are those of the same
//! seeds run in process, and a simulator that goes away is a clear error, not a hang.

use std::time::{Duration, Instant};

use skillbus_bus::env::RemoteEnv;
use skillbus_bus::msg::{Action, Transition};
use skillbus_bus::{BusError, Env, EnvError, Name};
use skillbus_sim::pinball::{Pinball, PinballConfig, PinballOptions};

use crate::support::{Hub, WAIT, collect};

fn in_process(config: &str, seed: u64, max_steps: Option<u64>) -> Pinball {
    Pinball::new(
        PinballConfig::resolve(config).unwrap(),
        PinballOptions {
            seed,
            max_steps,
            ..PinballOptions::default()
        },
    )
}

#[test]
fn client_process_sees_the_in_process_transitions() {
    let hub = Hub::new("remote-env");
    let env = Name::new("env", "pinball").unwrap();
    let captured = collect::<Transition>(&hub.bus, hub.bus.keys().sim_transitions(&env));
    let mut sim = hub.spawn(
        "sim",
        &[
            "sim", "pinball", "--config", "medium", "--name", "pinball", "--seed", "3",
        ],
    );
    sim.wait_for_line("serving Pinball", WAIT);
    let mut agent = hub.spawn(
        "agent",
        &[
            "agent",
            "random",
            "--env",
            "pinball",
            "--episodes",
            "3",
            "--max-steps",
            "300",
            "--seed",
            "11",
        ],
    );
    let status = agent.wait_exit(Duration::from_secs(60));
    assert!(status.success(), "agent failed:\n{}", agent.seen.join("\n"));
    // Three episodes, each ending at the goal or at the agent's 300-step cap.
    let episode_ends = |ts: &[Transition]| ts.iter().filter(|t| t.done() || t.t == 299).count();
    let transitions = captured.wait_until("three episodes of transitions", WAIT, |got| {
        episode_ends(got) == 3
    });
    let mut episodes: Vec<Vec<Transition>> = Vec::new();
    for t in transitions.iter().cloned() {
        if t.t == 0 {
            episodes.push(Vec::new());
        }
        episodes
            .last_mut()
            .expect("episodes start at t = 0")
            .push(t);
    }
    assert_eq!(episodes.len(), 3);

    // Replay the captured actions in process with the same seeds: identical to the last bit.
    let mut local = in_process("medium", 3, None);
    for (episode, chunk) in episodes.iter().enumerate() {
        // The random agent resets episode e with seed (seed + e).
        let obs = local.reset(Some(11 + episode as u64)).unwrap();
        assert_eq!(obs.state, chunk[0].state, "start of episode {episode}");
        for remote in chunk {
            let mine = local.step(&remote.action).unwrap();
            assert_eq!(&mine, remote, "episode {episode} step {}", remote.t);
        }
    }
    // The agent printed one line per episode, with the returns of these transitions.
    let ret0: f64 = episodes[0].iter().map(|t| t.reward).sum();
    assert!(
        agent.seen.iter().any(|l| l.contains(&format!("{ret0:.1}"))),
        "{:?}",
        agent.seen
    );
}

#[test]
fn remote_env_steps_equal_in_process_and_fail_fast_when_the_sim_dies() {
    let hub = Hub::new("remote-env-direct");
    let mut sim = hub.spawn(
        "sim",
        &[
            "sim",
            "pinball",
            "--config",
            "hard",
            "--name",
            "pb",
            "--max-steps",
            "50",
        ],
    );
    sim.wait_for_line("serving Pinball", WAIT);
    let name = Name::new("env", "pb").unwrap();
    let mut remote = RemoteEnv::connect(&hub.bus, &name, WAIT, Duration::from_secs(2)).unwrap();
    let mut local = in_process("hard", 0, Some(50));
    assert_eq!(remote.spec(), local.spec());
    for episode in 0..2u64 {
        assert_eq!(
            remote.reset(Some(episode)).unwrap(),
            local.reset(Some(episode)).unwrap()
        );
        for t in 0..50u32 {
            let a = Action::Discrete((t * 7 + episode as u32) % 5);
            assert_eq!(remote.step(&a).unwrap(), local.step(&a).unwrap());
        }
        // The step cap ended the episode on both sides.
        assert!(matches!(
            remote.step(&Action::Discrete(0)),
            Err(EnvError::EpisodeOver { .. })
        ));
    }
    assert!(matches!(
        remote.step(&Action::Discrete(9)),
        Err(EnvError::InvalidAction(_)) | Err(EnvError::EpisodeOver { .. })
    ));
    remote.reset(None).unwrap();
    assert!(matches!(
        remote.step(&Action::Discrete(9)),
        Err(EnvError::InvalidAction(_))
    ));

    sim.kill9();
    let start = Instant::now();
    let err = remote.step(&Action::Discrete(1)).unwrap_err();
    assert!(
        start.elapsed() < Duration::from_secs(4),
        "took {:?}",
        start.elapsed()
    );
    assert!(
        matches!(
            skillbus_bus::env::bus_error(&err),
            Some(BusError::NoResponder { .. } | BusError::Timeout { .. })
        ),
        "unexpected error: {err}"
    );
    assert!(err.to_string().contains("sim/pb/step"), "{err}");
}

#[test]
fn two_clients_on_one_simulator_get_a_clear_error() {
    let hub = Hub::new("remote-env-shared");
    let mut sim = hub.spawn("sim", &["sim", "pinball", "--name", "shared"]);
    sim.wait_for_line("serving Pinball", WAIT);
    let name = Name::new("env", "shared").unwrap();
    let mut a = RemoteEnv::connect(&hub.bus, &name, WAIT, Duration::from_secs(2)).unwrap();
    let mut b = RemoteEnv::connect(&hub.bus, &name, WAIT, Duration::from_secs(2)).unwrap();
    a.reset(Some(1)).unwrap();
    a.step(&Action::Discrete(0)).unwrap();
    b.reset(Some(2)).unwrap();
    let err = a.step(&Action::Discrete(0)).unwrap_err();
    assert!(err.to_string().contains("another client"), "{err}");
}
