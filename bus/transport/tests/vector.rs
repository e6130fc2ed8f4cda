//! Vector environments on loopback: batches are exactly the single steps they hold, slots
//! split into `RemoteEnv`s batch their calls, and bad batches are refused with reasons.
#![allow(clippy::unwrap_used)]
use std::sync::atomic::Ordering;
use std::time::Duration;

use skillbus_bus::env::{RemoteEnv, VecEnv, serve_envs};
use skillbus_bus::msg::{Action, BatchActions, BatchRequest, SlotReset, Transition};
use skillbus_bus::{BusError, Env, Name};
use skillbus_sim::pinball::{Pinball, PinballConfig, PinballOptions, Rules};
use skillbus_test_support::loopback_pair;

const WAIT: Duration = Duration::from_secs(10);
const TIMEOUT: Duration = Duration::from_secs(5);

fn pinball(seed: u64, max_steps: u64) -> Pinball {
    Pinball::new(
        PinballConfig::resolve("simple").unwrap(),
        PinballOptions {
            rules: Rules::Java,
            seed,
            max_steps: Some(max_steps),
        },
    )
}

/// Slot k's action at call `i`: varied, and the same in process and over the bus.
fn action(k: usize, i: usize) -> u32 {
    ((k * 7 + i * 3 + i / 5) % 5) as u32
}

#[test]
fn vector_steps_equal_single_in_process_steps_with_autoreset() {
    let (server, client) = loopback_pair("vector-steps");
    let name = Name::new("env", "pinball").unwrap();
    let envs: Vec<Pinball> = (0..8).map(|k| pinball(40 + k, 12 + k)).collect();
    let served = serve_envs(&server, &name, envs).unwrap();
    let mut remote = VecEnv::connect(&client, &name, WAIT, TIMEOUT).unwrap();
    assert_eq!((remote.envs(), remote.spec().envs), (8, 8));

    let mut local: Vec<Pinball> = (0..8).map(|k| pinball(40 + k, 12 + k)).collect();
    let mut live = [false; 8];
    let (mut steps, mut resets) = (0, 0);
    for i in 0..60 {
        let actions = BatchActions::Discrete((0..8).map(|k| action(k, i)).collect());
        let reply = remote.step(&actions).unwrap();
        let mut expected_obs = vec![];
        let mut expected_steps: Vec<(u32, Transition)> = vec![];
        for (k, env) in local.iter_mut().enumerate() {
            if live[k] {
                let tr = env.step(&Action::Discrete(action(k, i))).unwrap();
                live[k] = !tr.done();
                expected_steps.push((k as u32, tr));
            } else {
                expected_obs.push((k as u32, env.reset(None).unwrap()));
                live[k] = true;
            }
        }
        let got_obs: Vec<_> = reply
            .observations
            .iter()
            .map(|o| (o.slot, o.observation.clone()))
            .collect();
        assert_eq!(got_obs, expected_obs, "call {i}");
        let got_steps: Vec<_> = (0..reply.steps.rows().unwrap())
            .map(|r| (reply.steps.slots[r], reply.steps.get(r)))
            .collect();
        assert_eq!(got_steps, expected_steps, "call {i}");
        assert!(reply.refused.is_empty());
        steps += got_steps.len() as u64;
        resets += got_obs.len() as u64;
    }
    assert!(resets > 8, "episodes ended and slots were reset ({resets})");
    let stats = served.stats();
    assert_eq!(stats.steps.load(Ordering::Relaxed), steps);
    assert_eq!(stats.resets.load(Ordering::Relaxed), resets);
    assert_eq!(stats.batches.load(Ordering::Relaxed), 60);

    // Seeded resets are functions of the seed, as single resets are.
    let seeds: Vec<Option<u64>> = (0..8).map(|k| Some(100 + k)).collect();
    let obs = remote.reset(&seeds).unwrap();
    for (k, o) in obs.iter().enumerate() {
        let expect = local[k].reset(Some(100 + k as u64)).unwrap();
        assert_eq!(o.state, expect.state);
    }
}

#[test]
fn slots_as_remote_envs_batch_concurrent_calls_and_match_in_process() {
    let (server, client) = loopback_pair("vector-slots");
    let name = Name::new("env", "pinball").unwrap();
    let served = serve_envs(&server, &name, (0..6).map(|k| pinball(k, 30)).collect()).unwrap();
    let slots = VecEnv::connect(&client, &name, WAIT, TIMEOUT)
        .unwrap()
        .into_slots()
        .unwrap();
    assert_eq!(slots.len(), 6);
    let run = |env: &mut dyn Env, k: usize| -> Vec<Transition> {
        let mut out = vec![];
        for episode in 0..3 {
            env.reset(if episode == 1 { Some(9) } else { None })
                .unwrap();
            for i in 0.. {
                let tr = env.step(&Action::Discrete(action(k, i))).unwrap();
                let done = tr.done();
                out.push(tr);
                if done {
                    break;
                }
            }
        }
        out
    };
    let remote: Vec<Vec<Transition>> = std::thread::scope(|s| {
        let handles: Vec<_> = slots
            .into_iter()
            .enumerate()
            .map(|(k, mut env)| s.spawn(move || run(&mut env, k)))
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for (k, got) in remote.iter().enumerate() {
        assert_eq!(got, &run(&mut pinball(k as u64, 30), k), "slot {k}");
    }
    let stats = served.stats();
    let steps = stats.steps.load(Ordering::Relaxed) + stats.resets.load(Ordering::Relaxed);
    let batches = stats.batches.load(Ordering::Relaxed);
    assert_eq!(
        steps,
        remote.iter().map(|r| r.len() as u64 + 3).sum::<u64>()
    );
    assert!(
        batches < steps,
        "concurrent calls share batches ({batches} batches for {steps} calls)"
    );
}

#[test]
fn bad_batches_are_refused_with_reasons_and_single_clients_are_turned_away() {
    let (server, client) = loopback_pair("vector-refusals");
    let name = Name::new("env", "pinball").unwrap();
    let _served = serve_envs(&server, &name, (0..3).map(|k| pinball(k, 50)).collect()).unwrap();
    let none: Vec<Pinball> = Vec::new();
    let err = serve_envs(&server, &Name::new("env", "none").unwrap(), none).unwrap_err();
    assert!(matches!(err, BusError::Config(_)), "{err}");
    let err = RemoteEnv::connect(&client, &name, WAIT, TIMEOUT).unwrap_err();
    assert!(matches!(err, BusError::Slots { envs: 3, .. }), "{err}");

    let mut vec = VecEnv::connect(&client, &name, WAIT, TIMEOUT).unwrap();
    let whole = |req: &BatchRequest| match vec.call(req) {
        Err(BusError::Remote { message, .. }) => message,
        other => panic!("expected a refusal, got {other:?}"),
    };
    let mut out_of_range = BatchRequest::default();
    out_of_range.resets.push(SlotReset {
        slot: 3,
        seed: None,
    });
    assert!(whole(&out_of_range).contains("slot 3 out of range"));
    let mut twice = BatchRequest::default();
    twice.resets.push(SlotReset {
        slot: 1,
        seed: None,
    });
    twice.steps.push(1, 0, 0, &Action::Discrete(0));
    assert!(whole(&twice).contains("slot 1 appears twice"));
    let mut ragged = BatchRequest::default();
    ragged.steps.push(0, 0, 0, &Action::Discrete(0));
    ragged.steps.ts.push(4);
    assert!(whole(&ragged).contains("differ in length"));

    // One slot out of step: it alone is refused, the others step.
    vec.reset(&[]).unwrap();
    let mut req = BatchRequest::default();
    req.steps.push(0, 0, 0, &Action::Discrete(1));
    req.steps.push(1, 0, 5, &Action::Discrete(1));
    req.steps.push(2, 0, 0, &Action::Discrete(1));
    let reply = vec.call(&req).unwrap();
    assert_eq!(reply.steps.slots, vec![0, 2]);
    assert_eq!(reply.refused.len(), 1);
    assert_eq!(reply.refused[0].slot, 1);
    assert!(
        reply.refused[0].reason.contains("out of sync"),
        "{:?}",
        reply.refused
    );
    // The cursor-keeping client reports a refusal as an error naming the slot.
    let err = vec
        .step(&BatchActions::Discrete(vec![1, 1, 1]))
        .unwrap_err();
    assert!(err.to_string().contains("slot 0"), "{err}");
    let err = vec.step(&BatchActions::Discrete(vec![1])).unwrap_err();
    assert!(err.to_string().contains("for 3 slots"), "{err}");
}
