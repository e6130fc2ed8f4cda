//! `skillbus record` and `skillbus info` with real processes: a recording stopped with SIGTERM
//! is complete (summary, zstd chunks) and holds every message of the run on its key's channel
//! with its schema, readable by Python's `mcap`; `replay --max` delivers every one of them again; a recorder killed with
//! SIGKILL leaves a file read up to its last chunk.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::time::Duration;

use skillbus_record::Info;
use zenoh::Wait;

use crate::support::{Hub, WAIT};

fn count(info: &Info, topic: &str) -> u64 {
    info.channels
        .iter()
        .find(|c| c.topic == topic)
        .map_or(0, |c| c.messages)
}

fn run_agent(hub: &Hub) {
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
        ],
    );
    assert!(agent.wait_exit(WAIT * 3).success(), "{:?}", agent.seen);
}

#[test]
fn a_recording_holds_every_message_and_survives_sigkill() {
    let hub = Hub::new("record");
    let dir = tempfile::tempdir().unwrap();
    let mut sim = hub.spawn("sim", &["sim", "pinball", "--name", "pinball"]);
    sim.wait_for_line("serving", WAIT);

    // Stopped as Ctrl-C stops it: a complete file.
    let path = dir.path().join("run.mcap");
    let mut rec = hub.spawn("record", &["record", "-o", path.to_str().unwrap()]);
    rec.wait_for_line("recording into", WAIT);
    std::thread::sleep(Duration::from_millis(500));
    run_agent(&hub);
    std::thread::sleep(Duration::from_millis(500));
    rec.term();
    assert!(rec.wait_exit(WAIT).success(), "{:?}", rec.seen);
    let info = Info::read(&path).unwrap();
    assert!(info.complete, "{info:?}");
    assert_eq!(info.compression, "zstd");
    assert_eq!(count(&info, "sim/pinball/transitions"), 900, "{info:?}");
    assert_eq!(count(&info, "metrics/random/episodes"), 3, "{info:?}");
    let transitions = info
        .channels
        .iter()
        .find(|c| c.topic == "sim/pinball/transitions")
        .unwrap();
    assert_eq!(
        transitions.schema.as_deref(),
        Some("skillbus.Transition/v1")
    );
    assert_eq!(transitions.message_encoding, "cbor");
    // The agent's join and leave.
    assert!(count(&info, "_liveliness") >= 2, "{info:?}");

    // Python's `mcap` reads it and cbor2 decodes its payloads.
    let script =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/python/read_recording.py");
    let out = std::process::Command::new(crate::support::python())
        .arg(&script)
        .arg(&path)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let line = text
        .lines()
        .find(|l| l.contains("\"sim/pinball/transitions\""))
        .unwrap_or_else(|| panic!("{text}"));
    let v: serde_json::Value = serde_json::from_str(line).unwrap();
    assert_eq!(v["messages"], 900, "{line}");
    assert_eq!(v["schema"], "skillbus.Transition/v1", "{line}");
    assert!(
        v["fields"].as_array().unwrap().iter().any(|f| f == "state"),
        "{line}"
    );

    // Replayed as fast as possible: every message arrives, on its key, with its encoding.
    let got = std::sync::Arc::new(std::sync::Mutex::new(std::collections::BTreeMap::<
        String,
        (u64, String),
    >::new()));
    let sink = got.clone();
    let keys = hub.bus.keys().clone();
    let _sub = hub
        .bus
        .session()
        .declare_subscriber(keys.under("**"))
        .callback(move |sample| {
            let topic = keys
                .relative(sample.key_expr().as_str())
                .unwrap()
                .to_owned();
            let mut m = sink.lock().unwrap();
            let e = m.entry(topic).or_insert((0, String::new()));
            e.0 += 1;
            e.1 = sample.encoding().to_string();
        })
        .wait()
        .unwrap();
    let mut replay = hub.spawn("replay", &["replay", path.to_str().unwrap(), "--max"]);
    let line = replay.wait_for_line("replayed", WAIT * 3);
    assert!(line.contains("replayed 903 messages"), "{line}");
    assert!(replay.wait_exit(WAIT).success());
    std::thread::sleep(Duration::from_millis(500));
    let got = got.lock().unwrap().clone();
    assert_eq!(
        got.get("sim/pinball/transitions"),
        Some(&(900, "application/cbor;skillbus.Transition/v1".to_owned())),
        "{got:?}"
    );
    assert_eq!(got.get("metrics/random/episodes").map(|x| x.0), Some(3));
    assert_eq!(got.values().map(|x| x.0).sum::<u64>(), 903, "{got:?}");

    // Killed outright once the run is over: everything up to the last closed chunk is there.
    let path = dir.path().join("killed.mcap");
    let mut rec = hub.spawn("record", &["record", "-o", path.to_str().unwrap()]);
    rec.wait_for_line("recording into", WAIT);
    std::thread::sleep(Duration::from_millis(500));
    run_agent(&hub);
    // Chunks close at least every second.
    std::thread::sleep(Duration::from_millis(2500));
    rec.kill9();
    let info = Info::read(&path).unwrap();
    assert!(!info.complete, "{info:?}");
    assert_eq!(count(&info, "sim/pinball/transitions"), 900, "{info:?}");
    assert!(info.render().contains("cut short"));
}
