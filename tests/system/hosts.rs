//! Several hosts for real: three network namespaces on a bridge (`Hosts`), the simulator on one
//! host and the learner on another, connected by their addresses only. The learner's returns are
//! those of the same seeds on one host — the step protocol is deterministic — with and without
//! 20 ms of round-trip latency (10 ms each way, through a delaying relay: this kernel has no
//! `netem`); the steps per second of each are printed. A partitioned host drops out of
//! `skillbus ps` and comes back once healed.

use std::path::Path;
use std::time::Duration;

use crate::support::{Hosts, Proc, WAIT, unique_namespace};

const EPISODES: usize = 3;

/// The flat agent's lines: (return, steps/s) per episode, once it has exited.
fn returns(agent: &mut Proc) -> Vec<(f64, f64)> {
    assert!(agent.wait_exit(WAIT * 6).success(), "{:?}", agent.seen);
    let rows: Vec<(f64, f64)> = agent
        .seen
        .iter()
        .map(|l| l.split_whitespace().collect::<Vec<_>>())
        .filter(|f| f.len() == 5 && f[0].parse::<u64>().is_ok())
        .map(|f| (f[1].parse().unwrap(), f[3].parse().unwrap()))
        .collect();
    assert_eq!(rows.len(), EPISODES, "{:?}", agent.seen);
    rows
}

fn args(ns: &str, net: &[String], rest: &[&str]) -> Vec<String> {
    let mut all = vec!["--namespace".to_owned(), ns.to_owned()];
    all.extend_from_slice(net);
    all.extend(rest.iter().map(|s| (*s).to_owned()));
    all
}

/// Runs the simulator on host `sim_host` and the flat agent on `agent_host`, through a link of
/// `delay` each way when given.
fn learn(
    hosts: &Hosts,
    sim_host: usize,
    agent_host: usize,
    delay: Option<Duration>,
) -> Vec<(f64, f64)> {
    let ns = unique_namespace("hosts");
    let sim_ep = hosts.endpoint(sim_host, 7447);
    let mut sim = hosts.spawn(
        sim_host,
        "sim",
        &args(
            &ns,
            &["--listen".into(), sim_ep.clone()],
            &["sim", "pinball", "--seed", "4"],
        ),
    );
    sim.wait_for_line("serving", WAIT);
    let relay = delay.map(|d| hosts.slow_link(sim_host, 7447, d));
    let target = relay.as_ref().map_or(sim_ep, |r| r.endpoint.clone());
    let mut net = vec!["--connect".to_owned(), target];
    if agent_host != sim_host {
        net.extend(["--listen".to_owned(), hosts.endpoint(agent_host, 7447)]);
    }
    let mut agent = hosts.spawn(
        agent_host,
        "agent",
        &args(
            &ns,
            &net,
            &[
                "agent",
                "flat",
                "--env",
                "pinball",
                "--episodes",
                "3",
                "--max-steps",
                "120",
                "--seed",
                "9",
                "--wait",
                "20",
            ],
        ),
    );
    let rows = returns(&mut agent);
    sim.term();
    rows
}

#[test]
fn learning_across_hosts_matches_one_host_with_and_without_latency() {
    let Some(hosts) = Hosts::new(3) else {
        return;
    };
    let one = learn(&hosts, 1, 1, None);
    let two = learn(&hosts, 0, 1, None);
    let slow = learn(&hosts, 0, 1, Some(Duration::from_millis(10)));
    let ret = |r: &[(f64, f64)]| r.iter().map(|x| x.0).collect::<Vec<_>>();
    assert_eq!(ret(&two), ret(&one), "across hosts = on one host");
    assert_eq!(ret(&slow), ret(&one), "with 20 ms of latency too");
    let rate = |r: &[(f64, f64)]| r.iter().map(|x| x.1).sum::<f64>() / r.len() as f64;
    eprintln!(
        "flat agent, steps/s: one host {:.0}, two hosts {:.0}, two hosts + 20 ms {:.0}",
        rate(&one),
        rate(&two),
        rate(&slow)
    );
    assert!(
        rate(&slow) < 60.0,
        "the latency was there: {:.0} steps/s",
        rate(&slow)
    );
    assert!(rate(&two) > 2.0 * rate(&slow), "and not on the direct link");
}

#[test]
fn a_partitioned_host_is_unreachable_and_reachable_again_once_healed() {
    let Some(hosts) = Hosts::new(2) else {
        return;
    };
    let ns = unique_namespace("partition");
    let ep = hosts.endpoint(0, 7447);
    let mut sim = hosts.spawn(
        0,
        "sim",
        &args(&ns, &["--listen".into(), ep.clone()], &["sim", "pinball"]),
    );
    sim.wait_for_line("serving", WAIT);
    // Whether `skillbus ps` on the other host lists the simulator.
    let sees_sim = |name: &str| {
        let mut p = hosts.spawn(
            1,
            name,
            &args(&ns, &["--connect".into(), ep.clone()], &["ps"]),
        );
        p.wait_exit(WAIT).success() && p.seen.iter().any(|l| l.contains("env pinball"))
    };
    assert!(sees_sim("ps-before"));
    hosts.partition(0);
    assert!(!sees_sim("ps-cut"), "the simulator is cut off");
    hosts.heal(0);
    crate::support::eventually("the simulator listed again after healing", WAIT, || {
        sees_sim("ps-healed").then_some(())
    });
    sim.term();
}

#[test]
fn one_manifest_runs_across_three_hosts_and_ps_shows_each_host() {
    let Some(hosts) = Hosts::new(3) else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let ns = unique_namespace("lan");
    // examples/hosts/lan.toml as it is, with these hosts' addresses and a short learner.
    let example = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/hosts/lan.toml");
    let mut manifest = std::fs::read_to_string(example).unwrap();
    for i in 0..3 {
        let theirs = format!("tcp/10.0.0.{}:7447", i + 1);
        assert!(manifest.contains(&theirs), "the example dials {theirs}");
        manifest = manifest.replace(&theirs, &hosts.endpoint(i, 7447));
    }
    let learner = r#"run = ["agent", "chaining", "--env", "pinball", "--episodes", "250", "--announce-every", "5"]"#;
    assert!(manifest.contains(learner), "the example's learner");
    manifest = manifest
        .replace(learner, r#"run = ["agent", "flat", "--env", "pinball", "--episodes", "2", "--max-steps", "100", "--wait", "30"]"#)
        .replace(r#"namespace = "lab""#, &format!("namespace = \"{ns}\""));
    let path = dir.path().join("lan.toml");
    std::fs::write(&path, manifest).unwrap();
    let path = path.display().to_string();
    let ups: Vec<Proc> = ["A", "B", "C"]
        .iter()
        .enumerate()
        .map(|(i, label)| {
            hosts.spawn(
                i,
                &format!("up-{label}"),
                &args(&ns, &[], &["up", &path, "--host", label]),
            )
        })
        .collect();
    let listed = crate::support::eventually("every host's processes in ps", WAIT * 3, || {
        let mut ps = hosts.spawn(
            2,
            "ps",
            &args(&ns, &["--connect".into(), hosts.endpoint(2, 7447)], &["ps"]),
        );
        let table = ps.wait_exit(WAIT).success().then(|| ps.seen.join("\n"))?;
        let has = |role: &str, host: &str| {
            table
                .lines()
                .any(|l| l.contains(role) && l.split_whitespace().any(|w| w == host))
        };
        (has("sim", "A") && has("library", "B") && has("library", "C") && has("cst", "C"))
            .then_some(table)
    });
    eprintln!("{listed}");
    let mut b = ups.into_iter().collect::<Vec<_>>();
    b[1].wait_for_line("learner exited (exit status: 0)", WAIT * 3);
    for up in &b {
        up.term();
    }
    for up in &mut b {
        assert!(up.wait_exit(WAIT).success(), "{:?}", up.seen);
    }
}
