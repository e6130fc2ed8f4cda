//! Faults between hosts (network namespaces): the learner's simulator cut off by a partition
//! for 10 s, and killed and started again. The learner reports the failed steps, retries with
//! backoff, and goes on with the episode afresh once the simulator is back: no crash, no
//! silent hang, every episode published, the cut-short attempts counted in its `EpisodeStat`s.
//! A library store cut off while skills are written catches up with every acknowledged version
//! once healed.

use std::time::{Duration, Instant};

use skillbus_bus::msg::EpisodeStat;
use skillbus_bus::{Bus, BusConfig, Name};

use crate::support::{Hosts, Proc, WAIT, collect, unique_namespace};

const EPISODES: u64 = 120;
/// The episode the agent has reached when the fault is made.
const FAULT_AT: u64 = 10;

fn args(ns: &str, rest: &[&str]) -> Vec<String> {
    let mut all = vec!["--namespace".to_owned(), ns.to_owned()];
    all.extend(rest.iter().map(|s| (*s).to_owned()));
    all
}

/// The simulator on host 0, listening on its address.
fn sim(hosts: &Hosts, ns: &str) -> Proc {
    let ep = hosts.endpoint(0, 7447);
    let mut sim = hosts.spawn(0, "sim", &args(ns, &["--listen", &ep, "sim", "pinball"]));
    sim.wait_for_line("serving", WAIT);
    sim
}

/// The flat agent on host 1, its episodes watched from the test's own session on the bridge.
fn agent(hosts: &Hosts, ns: &str) -> (Proc, crate::support::Collected<EpisodeStat>, Bus) {
    let (sim_ep, own_ep) = (hosts.endpoint(0, 7447), hosts.endpoint(1, 7447));
    let bus = Bus::open(&BusConfig {
        namespace: Name::new("namespace", ns).unwrap(),
        connect: vec![own_ep.clone()],
        listen: vec![format!("tcp/{}:0", hosts.bridge_addr())],
        ..BusConfig::default()
    })
    .unwrap();
    let name = Name::new("agent", "flat").unwrap();
    let stats = collect::<EpisodeStat>(&bus, bus.keys().episodes(&name));
    let episodes = EPISODES.to_string();
    let agent = hosts.spawn(
        1,
        "agent",
        &args(
            ns,
            &[
                "--connect",
                &sim_ep,
                "--listen",
                &own_ep,
                "agent",
                "flat",
                "--env",
                "pinball",
                "--episodes",
                &episodes,
                "--max-steps",
                "60",
                "--seed",
                "2",
                "--timeout",
                "1",
                "--wait",
                "20",
            ],
        ),
    );
    (agent, stats, bus)
}

/// Waits for the agent's episode `e` line.
fn reach(agent: &mut Proc, e: u64) {
    agent.wait_for_line(&format!("{e:>7}  "), WAIT);
}

/// Checks the end: success, every episode reported and published, some cut short; returns the
/// interrupted attempts.
fn finished(agent: &mut Proc, stats: &crate::support::Collected<EpisodeStat>) -> u32 {
    assert!(agent.wait_exit(WAIT * 6).success(), "{:?}", agent.seen);
    let lines = agent
        .seen
        .iter()
        .filter(|l| {
            l.split_whitespace()
                .next()
                .is_some_and(|f| f.parse::<u64>().is_ok())
        })
        .count();
    assert_eq!(lines as u64, EPISODES, "{:?}", agent.seen);
    // The watcher's subscription may reach the agent after its first episodes; from the
    // episode the fault was made at, every one must be there.
    let all = stats.wait_until("the last episode", WAIT, |s| {
        s.iter().any(|x| x.episode == EPISODES - 1)
    });
    let episodes: Vec<u64> = all
        .iter()
        .map(|s| s.episode)
        .filter(|&e| e >= FAULT_AT)
        .collect();
    let expected: Vec<u64> = (FAULT_AT..EPISODES).collect();
    assert_eq!(episodes, expected, "in order, none twice");
    let interrupted: u32 = all.iter().map(|s| s.interrupted).sum();
    assert!(interrupted > 0, "the cut-short attempts are in the stats");
    assert!(
        agent.seen.iter().any(|l| l.contains("retrying in")),
        "{:?}",
        agent.seen
    );
    interrupted
}

#[test]
fn a_partitioned_simulator_is_waited_for_and_learning_resumes() {
    let Some(hosts) = Hosts::new(2) else {
        return;
    };
    let ns = unique_namespace("partition-learn");
    let sim = sim(&hosts, &ns);
    let (mut agent, stats, _bus) = agent(&hosts, &ns);
    reach(&mut agent, FAULT_AT);
    hosts.partition(0);
    std::thread::sleep(Duration::from_secs(10));
    hosts.heal(0);
    let healed = Instant::now();
    agent.wait_for_line("the simulator is back", WAIT * 3);
    let recovery = healed.elapsed();
    let interrupted = finished(&mut agent, &stats);
    eprintln!(
        "partition of 10 s: learning resumed {:.1} s after healing, {interrupted} attempts cut short",
        recovery.as_secs_f64()
    );
    sim.term();
}

#[test]
fn a_restarted_simulator_is_found_again_without_restarting_the_learner() {
    let Some(hosts) = Hosts::new(2) else {
        return;
    };
    let ns = unique_namespace("restart-learn");
    let mut first = sim(&hosts, &ns);
    let (mut agent, stats, _bus) = agent(&hosts, &ns);
    reach(&mut agent, FAULT_AT);
    first.kill9();
    std::thread::sleep(Duration::from_secs(2));
    let restarted = Instant::now();
    let second = sim(&hosts, &ns);
    agent.wait_for_line("the simulator is back", WAIT * 3);
    let recovery = restarted.elapsed();
    let interrupted = finished(&mut agent, &stats);
    eprintln!(
        "simulator killed, restarted 2 s later: learning resumed {:.1} s after the restart, \
         {interrupted} attempts cut short",
        recovery.as_secs_f64()
    );
    second.term();
}

/// The test's own session on the bridge, connected to `hosts`' endpoints on 7447.
fn watcher(hosts: &Hosts, ns: &str, of: &[usize]) -> Bus {
    Bus::open(&BusConfig {
        namespace: Name::new("namespace", ns).unwrap(),
        connect: of.iter().map(|&i| hosts.endpoint(i, 7447)).collect(),
        listen: vec![format!("tcp/{}:0", hosts.bridge_addr())],
        ..BusConfig::default()
    })
    .unwrap()
}

#[test]
fn a_partitioned_store_catches_up_with_every_acknowledged_version() {
    use skillbus_library::service::LibraryClient;
    use skillbus_library::synth::{pinball_spec, skill};
    let Some(hosts) = Hosts::new(2) else {
        return;
    };
    let ns = unique_namespace("catch-up");
    let dir = tempfile::tempdir().unwrap();
    let store = |i: usize| {
        let db = dir
            .path()
            .join(format!("store-{i}.db"))
            .display()
            .to_string();
        let (own, other) = (hosts.endpoint(i, 7447), hosts.endpoint(1 - i, 7447));
        let mut p = hosts.spawn(
            i,
            &format!("store-{i}"),
            &args(
                &ns,
                &[
                    "--listen",
                    &own,
                    "--connect",
                    &other,
                    "library",
                    "serve",
                    "--db",
                    &db,
                    "--sync-interval",
                    "1",
                    "--no-fetch-specs",
                ],
            ),
        );
        p.wait_for_line("library serving", WAIT);
        p
    };
    let (a, mut b) = (store(0), store(1));
    let bus = watcher(&hosts, &ns, &[0, 1]);
    let client = LibraryClient::new(&bus, Duration::from_secs(3));
    crate::support::eventually("both stores", WAIT, || {
        client.stats().ok().filter(|s| s.len() == 2)
    });
    client.register_env("pinball", &pinball_spec()).unwrap();
    hosts.partition(1);
    // A short cut is bridged by TCP's retransmissions (the announcements arrive late, live);
    // past Zenoh's lease (10 s) the session is closed, and what is missed must be caught up.
    std::thread::sleep(Duration::from_secs(12));
    // Writes while the second store is cut off: each retried until a store acknowledges it.
    let written = 40u64;
    for k in 0..written {
        let def = skill(&format!("cut-{k}"), 1);
        crate::support::eventually("an acknowledged write", WAIT * 2, || client.put(&def).ok());
    }
    hosts.heal(1);
    let healed = Instant::now();
    let stats = crate::support::eventually("both stores to hold every version", WAIT * 3, || {
        client
            .stats()
            .ok()
            .filter(|s| s.len() == 2 && s.iter().all(|x| x.versions == written))
    });
    let converged = healed.elapsed();
    // The cut-off store got them by catching up, not live: the partition held.
    b.wait_for_line("caught up with store", WAIT);
    let caught: u64 = b
        .seen
        .iter()
        .filter_map(|l| l.split("caught up with store ").nth(1))
        .filter_map(|rest| {
            rest.split(": ")
                .nth(1)?
                .split(' ')
                .next()?
                .parse::<u64>()
                .ok()
        })
        .sum();
    assert_eq!(caught, written, "{:?}", b.seen);
    eprintln!(
        "store partitioned past its lease during {written} acknowledged writes: both hold all \
         {written} versions {:.1} s after healing, {caught} of them caught up ({} stores)",
        converged.as_secs_f64(),
        stats.len()
    );
    a.term();
    b.term();
}
