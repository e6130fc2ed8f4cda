//! The recorder on a real Zenoh session against a served Pinball: split into files of a
//! given size, each file starting with the env's spec and world; every transition recorded
//! once across the files; the whole episodes read back from them equal what the client saw;
//! and a replay of the files leaves the derived channels out.
#![allow(clippy::unwrap_used)]

use std::time::{Duration, Instant};

use skillbus_bus::Name;
use skillbus_bus::env::{RemoteEnv, serve_env};
use skillbus_bus::msg::{Action, Trajectory};
use skillbus_record::{Info, RecordConfig, Recorder, ViewConfig, experience};
use skillbus_sim::pinball::{Pinball, PinballConfig, PinballOptions};
use skillbus_wire::Env;

fn count(info: &Info, topic: &str) -> u64 {
    info.channels
        .iter()
        .find(|c| c.topic == topic)
        .map_or(0, |c| c.messages)
}

#[test]
fn a_split_recording_holds_every_transition_once_and_its_episodes_whole() {
    let (server, client) = skillbus_test_support::loopback_pair("recorder");
    let name = Name::new("env", "pinball").unwrap();
    let sim = Pinball::new(
        PinballConfig::resolve("simple").unwrap(),
        PinballOptions {
            max_steps: Some(250),
            ..PinballOptions::default()
        },
    );
    let _served = serve_env(&server, &name, sim).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    let recorder = Recorder::start(
        &server,
        RecordConfig {
            keys: vec![],
            exclude: vec![],
            path: path.clone(),
            views: Some(ViewConfig::default()),
            split_bytes: Some(40_000),
        },
    )
    .unwrap();
    let mut env = RemoteEnv::connect(
        &client,
        &name,
        Duration::from_secs(10),
        Duration::from_secs(5),
    )
    .unwrap();
    // Let the recorder's subscription reach the simulator before the first step.
    std::thread::sleep(Duration::from_millis(500));

    // Episodes for 3.5 s, so several chunks close (at least one a second).
    let mut seen: Vec<Trajectory> = Vec::new();
    let began = Instant::now();
    let mut e = 0u64;
    while began.elapsed() < Duration::from_millis(3500) {
        let obs = env.reset(Some(e)).unwrap();
        let mut steps = Vec::new();
        loop {
            let t = env
                .step(&Action::Discrete(((steps.len() / 7) % 5) as u32))
                .unwrap();
            let done = t.done();
            steps.push(t);
            if done {
                break;
            }
        }
        seen.push(Trajectory::from_transitions(
            format!("pinball-e{}", obs.episode),
            "recording".into(),
            "pinball".into(),
            &steps,
        ));
        e += 1;
    }
    std::thread::sleep(Duration::from_millis(500));
    let stats = recorder.stop().unwrap();
    assert!(stats.files.len() >= 2, "{stats:?}");
    assert_eq!(stats.files[0], path);
    assert_eq!(stats.files[1], dir.path().join("run-1.mcap"));

    let steps: usize = seen.iter().map(|t| t.actions.len()).sum();
    let mut recorded = 0;
    for f in &stats.files {
        let info = Info::read(f).unwrap();
        assert!(info.complete);
        recorded += count(&info, "sim/pinball/transitions");
        // Every file can be drawn on its own: the spec and the world are in each.
        assert_eq!(count(&info, "_spec/pinball"), 1, "{info:?}");
        assert!(count(&info, "/scene/pinball/world") >= 1, "{info:?}");
        let scene = info
            .channels
            .iter()
            .find(|c| c.topic == "/scene/pinball")
            .unwrap();
        assert_eq!(scene.schema.as_deref(), Some("foxglove.SceneUpdate"));
        assert_eq!(scene.message_encoding, "json");
    }
    assert_eq!(recorded, steps as u64);
    assert_eq!(stats.messages, steps as u64);

    // Read back: every episode whole, bit for bit.
    let x = experience(&stats.files).unwrap();
    assert_eq!(x.partial, 0);
    assert_eq!(x.episodes, seen);
    assert_eq!(x.specs["pinball"], *env.spec());
    assert!(x.trajectories.is_empty());
}
