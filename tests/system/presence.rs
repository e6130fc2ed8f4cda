//! Presence: `skillbus ps` lists live processes, and a SIGKILLed one disappears within the lease.

use std::sync::mpsc;
use std::time::{Duration, Instant};

use skillbus_bus::presence::PresenceEvent;

use crate::support::{Hub, Proc, WAIT};

fn ps(hub: &Hub) -> Vec<serde_json::Value> {
    let mut args = hub.flags();
    args.extend(["ps".into(), "--json".into()]);
    let mut p = Proc::spawn("ps", &args, &[]);
    assert!(p.wait_exit(WAIT).success());
    p.seen
        .iter()
        .filter_map(|l| serde_json::from_str(l).ok())
        .collect()
}

#[test]
fn killed_process_disappears_from_ps() {
    let hub = Hub::new("presence");
    let (tx, events) = mpsc::channel();
    let _watch = hub.bus.watch_presence(true, move |e| {
        let _ = tx.send(e);
    });
    let mut sim = hub.spawn(
        "sim",
        &["--instance", "victim", "sim", "pinball", "--name", "p"],
    );
    sim.wait_for_line("serving Pinball", WAIT);
    let joined = events.recv_timeout(WAIT).unwrap();
    assert_eq!(
        joined,
        PresenceEvent::Joined {
            role: "sim".into(),
            instance: "victim".into()
        }
    );

    let listed = ps(&hub);
    let me = listed
        .iter()
        .find(|p| p["instance"] == "victim")
        .unwrap_or_else(|| panic!("{listed:?}"));
    assert_eq!(me["role"], "sim");
    assert_eq!(me["pid"], sim.pid());
    assert!(me["host"].as_str().is_some_and(|h| !h.is_empty()));

    sim.kill9();
    let killed = Instant::now();
    // Zenoh's default lease is 10 s; a killed process's TCP links close at once.
    let lease = Duration::from_secs(10);
    loop {
        match events.recv_timeout(lease + Duration::from_secs(2)) {
            Ok(PresenceEvent::Left { instance, .. }) if instance == "victim" => break,
            Ok(_) => {}
            Err(_) => panic!("no leave event within the lease"),
        }
    }
    assert!(
        killed.elapsed() <= lease,
        "left after {:?}",
        killed.elapsed()
    );
    assert!(!ps(&hub).iter().any(|p| p["instance"] == "victim"));
}
