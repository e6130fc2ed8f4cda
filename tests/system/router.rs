//! `skillbus router`: two sites joined by routers (the second router connects to the first),
//! and processes in client mode that reach each other only through them — a simulator behind
//! one router and an agent behind the other learn nothing of each other's endpoints, yet the
//! agent's episodes run and `skillbus ps` (also a client) lists everyone with what they serve.

use std::time::Duration;

use crate::support::{Proc, WAIT, unique_namespace};

fn skillbus(name: &str, ns: &str, args: &[&str]) -> Proc {
    let mut all = vec!["--namespace".to_owned(), ns.to_owned()];
    all.extend(args.iter().map(|s| (*s).to_owned()));
    Proc::spawn(name, &all, &[])
}

#[test]
fn clients_of_two_sites_reach_each_other_through_their_routers() {
    let ns = unique_namespace("router");
    let start_router = |name: &str, args: &[&str]| {
        let mut all = vec!["router", "--listen", "tcp/127.0.0.1:0"];
        all.extend_from_slice(args);
        let mut router = skillbus(name, &ns, &all);
        let line = router.wait_for_line("router listening on", WAIT);
        let endpoint = line[line.find("tcp/").unwrap()..]
            .split([',', ' '])
            .next()
            .unwrap()
            .trim()
            .to_owned();
        (router, endpoint)
    };
    let (mut router, endpoint) = start_router("router-a", &[]);
    let (router_b, endpoint_b) = start_router("router-b", &["--connect", endpoint.as_str()]);
    let client = |name: &str, behind: &str, args: &[&str]| {
        let mut all = vec!["--mode", "client", "--connect", behind];
        all.extend_from_slice(args);
        skillbus(name, &ns, &all)
    };
    let mut sim = client("sim", &endpoint, &["sim", "pinball", "--name", "pinball"]);
    sim.wait_for_line("serving", WAIT);
    let mut agent = client(
        "agent",
        &endpoint_b,
        &[
            "agent",
            "random",
            "--env",
            "pinball",
            "--episodes",
            "2",
            "--max-steps",
            "50",
        ],
    );
    assert!(agent.wait_exit(WAIT * 2).success(), "{:?}", agent.seen);
    assert_eq!(
        agent.seen.iter().filter(|l| l.contains(" cap ")).count(),
        2,
        "{:?}",
        agent.seen
    );
    let mut ps = client("ps", &endpoint_b, &["ps"]);
    assert!(ps.wait_exit(WAIT).success(), "{:?}", ps.seen);
    let table = ps.seen.join("\n");
    assert!(
        table.contains("router") && table.contains(&format!("router {endpoint}")),
        "{table}"
    );
    assert!(table.contains("env pinball"), "{table}");
    // Without the first site's router, the second site cannot reach the simulator.
    router.term();
    assert!(router.wait_exit(WAIT).success(), "{:?}", router.seen);
    std::thread::sleep(Duration::from_millis(500));
    let mut lost = client(
        "agent",
        &endpoint_b,
        &[
            "agent",
            "random",
            "--env",
            "pinball",
            "--episodes",
            "1",
            "--wait",
            "2",
        ],
    );
    assert!(!lost.wait_exit(WAIT).success(), "{:?}", lost.seen);
    sim.term();
    router_b.term();
}
