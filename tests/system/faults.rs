//! Faults between hosts (network namespaces): the learner's simulator cut off by a partition
//! for 10 s, and killed and started again. The learner reports the failed steps, retries with
//! backoff, and goes on with the episode afresh once the simulator is back: no crash, no
//! silent hang, every episode published, the cut-short attempts counted in its `EpisodeStat`s.

use std::time::{Duration, Instant};

use skillbus_bus::msg::EpisodeStat;
use skillbus_bus::{Bus, BusConfig, Name};

use crate::support::{Hosts, Proc, WAIT, collect, unique_namespace};

const EPISODES: u64 = 120;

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
    let all = stats.wait_until("every episode", WAIT, |s| s.len() as u64 == EPISODES);
    let episodes: Vec<u64> = all.iter().map(|s| s.episode).collect();
    assert_eq!(
        episodes,
        (0..EPISODES).collect::<Vec<_>>(),
        "in order, none twice"
    );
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
    reach(&mut agent, 10);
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
    reach(&mut agent, 10);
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
