//! The skill-chaining agent as a process: against a simulator process it reaches exactly the
//! learning curve the same agent reaches in process with the same seeds, publishes its episodes,
//! and announces the skills whose initiation sets converged.

use std::sync::mpsc;
use std::time::Duration;

use skillbus_bus::endpoints::Update;
use skillbus_bus::msg::{ClassifierKind, EpisodeStat, SkillDef, Termination};
use skillbus_bus::{Env, Name};
use skillbus_chaining::{ChainingAgent, ChainingConfig};
use skillbus_sim::pinball::{Pinball, PinballConfig, PinballOptions};

use crate::support::{Hub, WAIT};

const EPISODES: u64 = 15;
const SEED: u64 = 67;

/// The same agent in process: Pinball seeded 0 (the sim's default), reset k with SEED + k.
fn in_process() -> Vec<(f64, u64)> {
    let mut cfg = ChainingConfig::pinball();
    cfg.tree.gestation = 2;
    cfg.task.max_steps = 3000;
    let mut env = Pinball::new(
        PinballConfig::builtin("simple").unwrap(),
        PinballOptions {
            seed: 0,
            ..PinballOptions::default()
        },
    );
    let mut agent = ChainingAgent::new(env.spec(), cfg, SEED).unwrap();
    (0..EPISODES)
        .map(|k| {
            let r = agent.episode(&mut env, Some(SEED + k), false).unwrap();
            (r.record.ret, r.record.steps)
        })
        .collect()
}

#[test]
fn chaining_agent_over_the_bus_matches_in_process_and_announces_skills() {
    let hub = Hub::new("chaining-agent");
    let agent = Name::new("agent", "chain-test").unwrap();
    let (tx, stats) = mpsc::channel();
    let _stats = hub
        .bus
        .subscribe::<EpisodeStat, _>(hub.bus.keys().episodes(&agent), move |u| {
            if let Update::Put { value, .. } = u {
                let _ = tx.send(value);
            }
        })
        .unwrap();
    let (stx, skills) = mpsc::channel();
    let _skills = hub
        .bus
        .subscribe::<SkillDef, _>(hub.bus.keys().all_skills(), move |u| {
            if let Update::Put { value, .. } = u {
                let _ = stx.send(value);
            }
        })
        .unwrap();
    let mut sim = hub.spawn(
        "sim",
        &["sim", "pinball", "--config", "simple", "--name", "pb-chain"],
    );
    sim.wait_for_line("serving Pinball", WAIT);
    let episodes = EPISODES.to_string();
    let seed = SEED.to_string();
    let mut proc = hub.spawn(
        "chaining",
        &[
            "agent",
            "chaining",
            "--env",
            "pb-chain",
            "--episodes",
            &episodes,
            "--seed",
            &seed,
            "--gestation",
            "2",
            "--max-steps",
            "3000",
            "--agent",
            "chain-test",
            "--announce-every",
            "0",
        ],
    );
    let expected = in_process();
    assert!(
        proc.wait_exit(Duration::from_secs(300)).success(),
        "{}",
        proc.seen.join("\n")
    );
    let got: Vec<EpisodeStat> = (0..EPISODES)
        .map(|_| stats.recv_timeout(WAIT).unwrap())
        .collect();
    let got: Vec<(f64, u64)> = got.iter().map(|s| (s.ret, s.steps)).collect();
    assert_eq!(
        got, expected,
        "per-episode returns over the bus vs in process"
    );

    // In process, this seed converges at least one initiation set within the run.
    let defs: Vec<SkillDef> = skills.try_iter().collect();
    assert!(
        !defs.is_empty(),
        "no skill announced; agent said:\n{}",
        proc.seen.join("\n")
    );
    for d in &defs {
        assert!(d.id.starts_with("chain-test-o"), "{}", d.id);
        assert_eq!(d.env, "pb-chain");
        assert!(d.version >= 1);
        assert_eq!(d.initiation.kind, ClassifierKind::Logistic);
        assert_eq!(d.initiation.max_distance, Some(0.1));
        assert!(!d.initiation.positives.is_empty());
        assert_eq!(d.initiation.weights.len(), 81);
        assert_eq!(d.policy.weights.len(), 5);
        assert!(d.policy.weights.iter().all(|w| w.len() == 256));
        match (&d.termination, &d.parent) {
            (Termination::Goal, None) => {}
            (Termination::InitiationOf(t), Some(p)) => assert_eq!(t, p),
            other => panic!("inconsistent target and parent: {other:?}"),
        }
    }
}
