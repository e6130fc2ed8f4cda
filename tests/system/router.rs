//! `skillbus router`: a Zenoh router, and processes in client mode that reach each other only
//! through it — a simulator and an agent on it learn nothing of each other's endpoints, yet the
//! agent's episodes run and `skillbus ps` (also a client) lists everyone with what they serve.

use std::time::Duration;

use crate::support::{Proc, WAIT, unique_namespace};

fn skillbus(name: &str, ns: &str, args: &[&str]) -> Proc {
    let mut all = vec!["--namespace".to_owned(), ns.to_owned()];
    all.extend(args.iter().map(|s| (*s).to_owned()));
    Proc::spawn(name, &all, &[])
}

#[test]
fn clients_reach_each_other_through_a_router() {
    let ns = unique_namespace("router");
    let mut router = skillbus("router", &ns, &["router", "--listen", "tcp/127.0.0.1:0"]);
    let line = router.wait_for_line("router listening on", WAIT);
    let endpoint = line[line.find("tcp/").unwrap()..]
        .split([',', ' '])
        .next()
        .unwrap()
        .trim()
        .to_owned();
    let client = |name: &str, args: &[&str]| {
        let mut all = vec!["--mode", "client", "--connect", endpoint.as_str()];
        all.extend_from_slice(args);
        skillbus(name, &ns, &all)
    };
    let mut sim = client("sim", &["sim", "pinball", "--name", "pinball"]);
    sim.wait_for_line("serving", WAIT);
    let mut agent = client(
        "agent",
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
    let mut ps = client("ps", &["ps"]);
    assert!(ps.wait_exit(WAIT).success(), "{:?}", ps.seen);
    let table = ps.seen.join("\n");
    assert!(
        table.contains("router") && table.contains(&format!("router {endpoint}")),
        "{table}"
    );
    assert!(table.contains("env pinball"), "{table}");
    // Without the router, a client finds no one: the simulator is out of its reach.
    router.term();
    assert!(router.wait_exit(WAIT).success(), "{:?}", router.seen);
    std::thread::sleep(Duration::from_millis(500));
    let mut lost = client(
        "agent",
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
}
