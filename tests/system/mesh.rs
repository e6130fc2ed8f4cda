//! Zero configuration on one machine: processes started with no bus flags find each other through
//! the well-known port, and losing the process that holds it does not split the others.
//!
//! The well-known endpoint is moved to a free port (`SKILLBUS_WELL_KNOWN`) so the test cannot meet
//! other skillbus processes on this machine; the code path is the default one.

use std::time::Duration;

use skillbus_bus::env::RemoteEnv;
use skillbus_bus::msg::Action;
use skillbus_bus::{Bus, BusConfig, Env, Name};

use crate::support::{Proc, WAIT, unique_namespace, well_known_port};

#[test]
fn processes_mesh_without_flags_and_survive_the_port_holder() {
    let ns = unique_namespace("mesh");
    let well_known = format!("tcp/127.0.0.1:{}", well_known_port());
    let env = [
        ("SKILLBUS_NAMESPACE", ns.as_str()),
        ("SKILLBUS_WELL_KNOWN", well_known.as_str()),
    ];
    let args = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<Vec<_>>();

    let mut holder = Proc::spawn("holder", &args(&["sim", "pinball", "--name", "a"]), &env);
    holder.wait_for_line("serving Pinball", WAIT);
    let mut other = Proc::spawn("other", &args(&["sim", "pinball", "--name", "b"]), &env);
    other.wait_for_line("serving Pinball", WAIT);

    // This test's session joins the same way (zero configuration).
    let bus = Bus::open(&BusConfig {
        namespace: Name::new("namespace", ns.clone()).unwrap(),
        well_known: well_known.clone(),
        ..BusConfig::default()
    })
    .unwrap();
    let timeout = Duration::from_secs(2);
    for name in ["a", "b"] {
        let mut e =
            RemoteEnv::connect(&bus, &Name::new("env", name).unwrap(), WAIT, timeout).unwrap();
        e.reset(Some(1)).unwrap();
        e.step(&Action::Discrete(0)).unwrap();
    }

    holder.kill9();
    // The others were meshed by gossip: still connected without the holder.
    let mut b = RemoteEnv::connect(&bus, &Name::new("env", "b").unwrap(), WAIT, timeout).unwrap();
    b.reset(Some(2)).unwrap();
    b.step(&Action::Discrete(1)).unwrap();

    // A newcomer finds them through whoever holds the well-known port next.
    let mut newcomer = Proc::spawn(
        "newcomer",
        &args(&[
            "agent",
            "random",
            "--env",
            "b",
            "--episodes",
            "1",
            "--max-steps",
            "20",
            "--wait",
            "15",
        ]),
        &env,
    );
    let status = newcomer.wait_exit(Duration::from_secs(40));
    assert!(
        status.success(),
        "newcomer could not reach env b:\n{}",
        newcomer.seen.join("\n")
    );
}
