//! The live dashboard in a real browser: `skillbus dash` beside a Pinball simulator, a
//! skill-chaining agent learning on it and a CST service; the test announces a skill, asks the
//! CST service for a segmentation and puts garbage on a transitions key; headless Chromium
//! (driven by playwright-core, `tests/browser/dash.mjs`) must show the processes with what they
//! serve, an episode count that rises, the ball on the table, the skill in the tree with its
//! initiation set, the CST answer and the garbage counted; a second page gets it all at once.
//! Screenshots of each view go to `target/dash-screenshots/`.

use std::path::Path;
use std::time::Duration;

use skillbus_bus::msg::{ModelLibrary, SegmentRequest};

use crate::support::fixtures::cst;
use crate::support::{Hub, WAIT, eventually};

#[test]
fn the_dashboard_shows_the_running_system_in_chromium() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let chromium = std::env::var("CHROMIUM").unwrap_or_else(|_| "/usr/bin/chromium".into());
    assert!(
        Path::new(&chromium).exists(),
        "{chromium} missing: install Debian's chromium (.ci/run does)"
    );
    assert!(
        root.join("tests/browser/node_modules/playwright-core")
            .exists(),
        "playwright-core missing: npm ci --prefix tests/browser (scripts/test.sh does)"
    );
    let hub = Hub::new("dash");
    let mut sim = hub.spawn("sim", &["sim", "pinball", "--name", "pinball"]);
    sim.wait_for_line("serving", WAIT);
    let mut dash = hub.spawn("dash", &["dash", "--port", "0"]);
    let line = dash.wait_for_line("dashboard at", WAIT);
    let url = line[line.find("http://").unwrap()..].trim().to_owned();
    let mut cst_service = hub.spawn("cst", &["serve", "cst", "--name", "cs"]);
    cst_service.wait_for_line("CST serving", WAIT);
    let agent = hub.spawn(
        "agent",
        &[
            "agent",
            "chaining",
            "--env",
            "pinball",
            "--episodes",
            "2000",
            "--max-steps",
            "400",
        ],
    );

    // A small tree of skills of the table, a segmentation, and garbage where transitions go.
    let skills: Vec<(String, skillbus_bus::msg::SkillDef)> = [
        ("demo-root", None, [0.85, 0.25]),
        ("demo-child", Some("demo-root"), [0.6, 0.5]),
        ("demo-grandchild", Some("demo-child"), [0.3, 0.7]),
    ]
    .into_iter()
    .map(|(id, parent, at)| {
        let mut def = skillbus_library::synth::skill_at(id, 1, &[at[0], at[1], 0.5, 0.5], 0.2);
        def.parent = parent.map(str::to_owned);
        let key = hub
            .bus
            .keys()
            .skill(&skillbus_bus::Name::new("skill", id).unwrap());
        (key, def)
    })
    .collect();
    let request = SegmentRequest {
        env: "synthetic".into(),
        library: ModelLibrary::Inline(cst::library()),
        trajectories: cst::demos(&cst::skills(42), 0, "synthetic"),
        params: cst::params(),
        id_prefix: Some("q".into()),
    };
    eventually("the CST answer", WAIT * 3, || {
        skillbus_services::cst::segment(&hub.bus, &request, WAIT).ok()
    });
    let garbage = hub
        .bus
        .keys()
        .sim_transitions(&skillbus_bus::Name::new("env", "pinball").unwrap());

    let out = root.join("target/dash-screenshots");
    std::fs::create_dir_all(&out).unwrap();
    let script = root.join("tests/browser/dash.mjs");
    let mut browser = std::process::Command::new("node")
        .arg(&script)
        .arg(&url)
        .arg(&out)
        .env("CHROMIUM", &chromium)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Announced (and garbled) again until the page has seen them: it may open after the first.
    let deadline = std::time::Instant::now() + Duration::from_secs(240);
    let status = loop {
        for (key, def) in &skills {
            hub.bus.put(key, def).unwrap();
        }
        hub.bus
            .put_raw(
                &garbage,
                b"\xff\x00 not cbor".to_vec(),
                zenoh::bytes::Encoding::from("application/cbor;skillbus.Transition/v1"),
            )
            .unwrap();
        if let Some(status) = browser.try_wait().unwrap() {
            break status;
        }
        assert!(
            std::time::Instant::now() < deadline,
            "the browser test hangs"
        );
        std::thread::sleep(Duration::from_millis(500));
    };
    let output = browser.wait_with_output().unwrap();
    let text = String::from_utf8_lossy(&output.stdout);
    assert!(
        status.success(),
        "{text}{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let seen: serde_json::Value = serde_json::from_str(text.trim()).unwrap();
    let processes: Vec<&str> = seen["processes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p.as_str().unwrap().split('/').next().unwrap())
        .collect();
    for role in ["sim", "dash", "cst", "agent"] {
        assert!(processes.contains(&role), "{role} missing: {seen}");
    }
    assert!(
        seen["serves"].as_str().unwrap().contains("env pinball"),
        "{seen}"
    );
    let episodes = seen["episodes"].as_array().unwrap();
    assert!(episodes[1].as_u64() > episodes[0].as_u64(), "{seen}");
    assert!(
        seen["world"].as_str().unwrap().contains("pinball"),
        "{seen}"
    );
    assert!(
        seen["tree"].as_str() == Some("demo-root>demo-child>demo-grandchild"),
        "{seen}"
    );
    assert!(
        seen["services"]
            .as_array()
            .unwrap()
            .iter()
            .any(|s| s.as_str().unwrap().contains("a tree of")),
        "{seen}"
    );
    assert!(
        seen["status"]
            .as_str()
            .unwrap()
            .contains("sim/pinball/transitions"),
        "{seen}"
    );
    assert!(seen["again"]["skills"].as_u64() >= Some(1), "{seen}");
    assert!(
        seen["again"]["episodes"].as_u64() >= episodes[1].as_u64(),
        "{seen}"
    );
    assert_eq!(seen["errors"].as_array().map(Vec::len), Some(0), "{seen}");
    for view in ["processes", "learning", "world", "skills", "services"] {
        assert!(out.join(format!("dash-{view}.png")).exists());
    }
    agent.term();
    cst_service.term();
    dash.term();
    assert!(dash.wait_exit(WAIT).success(), "{:?}", dash.seen);
    sim.term();
}
