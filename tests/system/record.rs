//! `skillbus record`, `replay` and `info` with real processes: a recording stopped with
//! SIGTERM is complete (summary, zstd chunks) and holds every message of the run on its key's
//! channel with its schema, beside the Foxglove channels, readable by Python's `mcap`;
//! `replay --max` delivers every bus message of a recorded chaining run again, in order, byte
//! for byte; a recorder killed with SIGKILL leaves a file read up to its last chunk, by
//! `skillbus info` and by Python alike; and a recording's trajectories replayed into a new
//! CST stream give the live run's skills.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::collections::BTreeMap;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use skillbus_bus::msg::SkillDef;
use skillbus_record::Info;
use skillbus_test_support::collect;
use zenoh::Wait;

use crate::support::{Hub, WAIT, eventually};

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

/// The bus's own messages of a recording, in file order: topic, Zenoh encoding, payload.
fn bus_messages(path: &std::path::Path) -> Vec<(String, String, Vec<u8>)> {
    let bytes = std::fs::read(path).unwrap();
    mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(Result::unwrap)
        .filter_map(|m| {
            let encoding = m.channel.metadata.get("zenoh_encoding")?.clone();
            (m.channel.topic != "_liveliness")
                .then(|| (m.channel.topic.clone(), encoding, m.data.into_owned()))
        })
        .collect()
}

/// Messages as topic, Zenoh encoding and payload, in order.
type Seen = Arc<Mutex<Vec<(String, String, Vec<u8>)>>>;

/// Every message under the hub's namespace, in arrival order.
fn listen(hub: &Hub) -> (Seen, zenoh::pubsub::Subscriber<()>) {
    let got: Seen = Arc::default();
    let sink = got.clone();
    let keys = hub.bus.keys().clone();
    let sub = hub
        .bus
        .session()
        .declare_subscriber(keys.under("**"))
        .callback(move |sample| {
            let topic = keys
                .relative(sample.key_expr().as_str())
                .unwrap()
                .to_owned();
            sink.lock().unwrap().push((
                topic,
                sample.encoding().to_string(),
                sample.payload().to_bytes().into_owned(),
            ));
        })
        .wait()
        .unwrap();
    (got, sub)
}

/// `read_recording.py`'s message count per channel.
fn python_counts(path: &std::path::Path) -> BTreeMap<String, u64> {
    let script =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/python/read_recording.py");
    let out = std::process::Command::new(crate::support::python())
        .arg(&script)
        .arg(path)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    text.lines()
        .map(|l| {
            let v: serde_json::Value = serde_json::from_str(l).unwrap();
            (
                v["topic"].as_str().unwrap().to_owned(),
                v["messages"].as_u64().unwrap(),
            )
        })
        .collect()
}

#[test]
fn a_recorded_chaining_run_replays_every_message_in_order_with_its_bytes() {
    let hub = Hub::new("record-chaining");
    let dir = tempfile::tempdir().unwrap();
    let mut sim = hub.spawn("sim", &["sim", "pinball", "--name", "pinball"]);
    sim.wait_for_line("serving", WAIT);
    let db = dir.path().join("lib.db").display().to_string();
    let mut store = hub.spawn(
        "store",
        &["library", "serve", "--db", &db, "--sync-interval", "0"],
    );
    store.wait_for_line("library serving", WAIT);
    let path = dir.path().join("run.mcap");
    let mut rec = hub.spawn("record", &["record", "-o", path.to_str().unwrap()]);
    rec.wait_for_line("recording into", WAIT);
    std::thread::sleep(Duration::from_millis(500));
    let mut agent = hub.spawn(
        "agent",
        &[
            "agent",
            "chaining",
            "--env",
            "pinball",
            "--episodes",
            "4",
            "--max-steps",
            "400",
            "--announce-every",
            "1",
        ],
    );
    assert!(agent.wait_exit(WAIT * 6).success(), "{:?}", agent.seen);
    std::thread::sleep(Duration::from_millis(500));
    rec.term();
    assert!(rec.wait_exit(WAIT).success(), "{:?}", rec.seen);

    let info = Info::read(&path).unwrap();
    assert!(info.complete, "{info:?}");
    let steps = count(&info, "sim/pinball/transitions");
    assert!(steps >= 4, "{info:?}");
    assert_eq!(count(&info, "metrics/chaining/episodes"), 4, "{info:?}");
    // The Foxglove channels beside them.
    assert_eq!(count(&info, "/metrics/chaining/episodes"), 4, "{info:?}");
    assert!(count(&info, "/scene/pinball") >= 4, "{info:?}");
    assert!(count(&info, "/scene/pinball/world") >= 1, "{info:?}");
    assert!(count(&info, "/log") >= 2, "{info:?}");
    assert_eq!(count(&info, "_spec/pinball"), 1, "{info:?}");
    // Python's reader counts what `skillbus info` counts, channel by channel.
    let expected: BTreeMap<String, u64> = info
        .channels
        .iter()
        .map(|c| (c.topic.clone(), c.messages))
        .collect();
    assert_eq!(python_counts(&path), expected);

    // Replayed as fast as possible: every bus message of the file arrives, in order, with
    // its key, encoding and bytes; the derived channels stay in the file.
    let recorded = bus_messages(&path);
    assert_eq!(
        recorded.len() as u64,
        info.messages
            - info
                .channels
                .iter()
                .filter(|c| c.topic.starts_with('/') || c.topic.starts_with('_'))
                .map(|c| c.messages)
                .sum::<u64>()
    );
    let (got, _sub) = listen(&hub);
    let mut replay = hub.spawn("replay", &["replay", path.to_str().unwrap(), "--max"]);
    let line = replay.wait_for_line("replayed", WAIT * 3);
    assert!(
        line.contains(&format!("replayed {} messages", recorded.len())),
        "{line}"
    );
    assert!(replay.wait_exit(WAIT).success());
    let got = eventually("every replayed message", WAIT, || {
        let g = got.lock().unwrap().clone();
        (g.len() >= recorded.len()).then_some(g)
    });
    assert_eq!(got.len(), recorded.len());
    for (k, (a, b)) in recorded.iter().zip(&got).enumerate() {
        assert_eq!(a, b, "message {k} of {}", recorded.len());
    }
    sim.term();
    store.term();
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
    let py = python_counts(&path);
    assert_eq!(py.get("sim/pinball/transitions"), Some(&900), "{py:?}");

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
    // Python's reader opens it too, and counts the same.
    let expected: BTreeMap<String, u64> = info
        .channels
        .iter()
        .map(|c| (c.topic.clone(), c.messages))
        .collect();
    assert_eq!(python_counts(&path), expected);
}

/// The last version of every skill a recording holds, its creation time (the wall clock of
/// the process that made it) set to 0, as CBOR: what must be equal bit for bit.
fn final_skills(path: &std::path::Path) -> BTreeMap<String, Vec<u8>> {
    let mut out = BTreeMap::new();
    for (topic, _, payload) in bus_messages(path) {
        if topic.starts_with("skills/") {
            let mut def: SkillDef = skillbus_bus::codec::decode_unchecked(&payload).unwrap();
            def.created_ms = 0;
            out.insert(def.id.clone(), skillbus_bus::codec::encode(&def).unwrap());
        }
    }
    out
}

fn serve_cst(hub: &Hub, lib: &str, params: &str) -> crate::support::Proc {
    let mut cst = hub.spawn(
        "cst",
        &[
            "serve",
            "cst",
            "--name",
            "cs",
            "--stream",
            "--library",
            lib,
            "--params",
            params,
        ],
    );
    cst.wait_for_line("CST serving", WAIT);
    cst
}

#[test]
fn a_recordings_trajectories_replayed_into_cst_give_the_live_skills_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    let (lib, params) = crate::cst::write_inputs(dir.path());
    let demos = crate::cst::demos("test");

    // Live: the stream segments two demonstrations while everything is recorded.
    let live = Hub::new("record-cst-live");
    let path = dir.path().join("live.mcap");
    let mut rec = live.spawn("record", &["record", "-o", path.to_str().unwrap()]);
    rec.wait_for_line("recording into", WAIT);
    let mut cst = serve_cst(&live, &lib, &params);
    let skills = collect::<SkillDef>(&live.bus, live.bus.keys().all_skills());
    // Each demonstration repeated until its tree is out (the stream ignores repeats), so the
    // recording holds d0 before d1, as the stream took them.
    for (k, d) in demos.iter().enumerate() {
        let version = k as u32 + 1;
        eventually("the stream's tree", Duration::from_secs(120), || {
            crate::cst::publish(&live.bus, d);
            std::thread::sleep(Duration::from_millis(300));
            skills
                .all()
                .iter()
                .any(|s| s.version == version)
                .then_some(())
        });
    }
    std::thread::sleep(Duration::from_millis(1500));
    cst.term();
    cst.wait_for_line("CST stream shutting down", WAIT);
    rec.term();
    assert!(rec.wait_exit(WAIT).success(), "{:?}", rec.seen);
    let live_skills = final_skills(&path);
    assert_eq!(live_skills.len(), 3, "{:?}", live_skills.keys());

    // Replayed into a new stream on another namespace: the same skills.
    let again = Hub::new("record-cst-replay");
    let out = dir.path().join("replayed.mcap");
    let mut rec = again.spawn(
        "record",
        &["record", "skills/**", "-o", out.to_str().unwrap()],
    );
    rec.wait_for_line("recording into", WAIT);
    let cst = serve_cst(&again, &lib, &params);
    let skills = collect::<SkillDef>(&again.bus, again.bus.keys().all_skills());
    let mut replay = again.spawn(
        "replay",
        &[
            "replay",
            path.to_str().unwrap(),
            "--max",
            "--keys",
            "trajectories/**",
        ],
    );
    assert!(replay.wait_exit(WAIT).success(), "{:?}", replay.seen);
    skills.wait_until("the replayed tree", Duration::from_secs(120), |s| {
        s.iter().filter(|d| d.version == 2).count() == 3
    });
    std::thread::sleep(Duration::from_millis(1500));
    cst.term();
    rec.term();
    assert!(rec.wait_exit(WAIT).success(), "{:?}", rec.seen);
    assert_eq!(final_skills(&out), live_skills);

    // And offline, in process: `cst segment` on the recording gives the same tree.
    let offline = dir.path().join("offline");
    let mut seg = again.spawn(
        "segment",
        &[
            "cst",
            "segment",
            path.to_str().unwrap(),
            "--library",
            &lib,
            "--params",
            &params,
            "--prefix",
            "cs-test",
            "--out",
            offline.to_str().unwrap(),
        ],
    );
    assert!(seg.wait_exit(WAIT * 3).success(), "{:?}", seg.seen);
    let text = seg.seen.join("\n");
    assert!(text.contains("2 trajectories"), "{text}");
    for (id, live) in &live_skills {
        let def: SkillDef = skillbus_bus::codec::decode_unchecked(
            &std::fs::read(offline.join(format!("{id}.cbor"))).unwrap(),
        )
        .unwrap();
        // The same segments, models, policies and tree; the initiation classifiers are fitted
        // once over both demonstrations there and retrained after each merge here.
        let lived: SkillDef = skillbus_bus::codec::decode_unchecked(live).unwrap();
        assert_eq!(def.provenance.note, lived.provenance.note, "{id}");
        assert_eq!(def.abstraction, lived.abstraction, "{id}");
        assert_eq!(def.policy, lived.policy, "{id}");
        assert_eq!(def.parent, lived.parent, "{id}");
    }
}
