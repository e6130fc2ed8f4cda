//! CST as processes: `skillbus serve cst --stream` segments two demonstrations published under
//! `trajectories/test/…`, merges them into one tree and publishes its skills, which a
//! `skillbus library serve` stores with the tree's parent links; and `skillbus cst segment` on
//! a CSV file prints the tree and writes its skills.

use std::path::Path;
use std::time::Duration;

use skillbus_bus::msg::{EnvSpec, SegmentParams, SkillDef, Trajectory};
use skillbus_bus::{Bus, Name};
use skillbus_library::params::Filter;
use skillbus_library::service::LibraryClient;

use crate::support::fixtures::cst;
use crate::support::{Hub, WAIT, eventually};

fn params() -> SegmentParams {
    cst::params()
}

pub(crate) fn demos(env: &str) -> Vec<Trajectory> {
    cst::demos(&cst::skills(42), 0, env)
}

/// The library file and the parameters file the processes read.
pub(crate) fn write_inputs(dir: &Path) -> (String, String) {
    let lib = dir.join("library.json");
    std::fs::write(&lib, serde_json::to_string(&cst::library()).unwrap()).unwrap();
    let params_file = dir.join("params.json");
    std::fs::write(&params_file, serde_json::to_string(&params()).unwrap()).unwrap();
    (lib.display().to_string(), params_file.display().to_string())
}

fn spec() -> EnvSpec {
    cst::spec()
}

pub(crate) fn publish(bus: &Bus, t: &Trajectory) {
    let key = bus.keys().trajectory(
        &Name::new("source", "test").unwrap(),
        &Name::new("id", t.id.as_str()).unwrap(),
    );
    bus.put(&key, t).unwrap();
}

#[test]
fn streamed_demonstrations_end_up_in_the_library_as_a_tree() {
    let hub = Hub::new("cst-stream");
    let dir = tempfile::tempdir().unwrap();
    let (lib, params_file) = write_inputs(dir.path());
    let db = dir.path().join("lib.db").display().to_string();
    let mut store = hub.spawn(
        "store",
        &["library", "serve", "--db", &db, "--sync-interval", "0"],
    );
    store.wait_for_line("library serving", WAIT);
    let client = LibraryClient::new(&hub.bus, WAIT);
    eventually("the env to be registered", WAIT, || {
        client.register_env("test", &spec()).ok()
    });
    let mut cst = hub.spawn(
        "cst",
        &[
            "serve",
            "cst",
            "--name",
            "cs",
            "--stream",
            "--library",
            &lib,
            "--params",
            &params_file,
        ],
    );
    cst.wait_for_line("CST serving", WAIT);
    let trajectories = demos("test");
    let filter = Filter {
        env: Some("test".into()),
        ..Filter::default()
    };
    // Repeated until the service's subscription is routed here (a repeat is ignored).
    let records = eventually(
        "the merged tree in the library",
        Duration::from_secs(120),
        || {
            for t in &trajectories {
                publish(&hub.bus, t);
            }
            std::thread::sleep(Duration::from_millis(500));
            let all = client.list_all(&filter).ok()?;
            (all.len() == 3 && all.iter().all(|r| r.skill.version == 2)).then_some(all)
        },
    );
    let by_id =
        |id: &str| -> &SkillDef { &records.iter().find(|r| r.skill.id == id).unwrap().skill };
    assert_eq!(by_id("cs-test-n0").parent, None);
    assert_eq!(by_id("cs-test-n1").parent.as_deref(), Some("cs-test-n0"));
    assert_eq!(by_id("cs-test-n2").parent.as_deref(), Some("cs-test-n1"));
    assert_eq!(by_id("cs-test-n2").abstraction.name, "x0");
    // Both demonstrations, in the order they arrived: d0's first publish can precede the
    // service's subscription while d1's does not.
    let mut from = by_id("cs-test-n0").provenance.trajectories.clone();
    from.sort();
    assert_eq!(from, ["d0", "d1"]);
    cst.term();
    cst.wait_for_line("CST stream shutting down", WAIT);
    store.term();
}

#[test]
fn cst_segment_reads_a_csv_file_and_writes_the_skills() {
    let hub = Hub::new("cst-cli");
    let dir = tempfile::tempdir().unwrap();
    let (lib, params_file) = write_inputs(dir.path());
    let mut csv = String::from("episode,x0,x1,x2,x3,progress,action,reward\n");
    for (e, t) in demos("demo").iter().enumerate() {
        for (k, s) in t.states.iter().enumerate() {
            let xs: Vec<String> = s.iter().map(|x| format!("{x:?}")).collect();
            let (a, r) = match (t.actions.get(k), t.rewards.get(k)) {
                (Some(skillbus_bus::msg::Action::Discrete(a)), Some(r)) => {
                    (a.to_string(), format!("{r:?}"))
                }
                _ => (String::new(), String::new()),
            };
            csv.push_str(&format!("{e},{},{a},{r}\n", xs.join(",")));
        }
    }
    let file = dir.path().join("demo.csv");
    std::fs::write(&file, csv).unwrap();
    let out = dir.path().join("skills");
    let file_s = file.display().to_string();
    let out_s = out.display().to_string();
    let mut p = hub.spawn(
        "cli",
        &[
            "cst",
            "segment",
            &file_s,
            "--library",
            &lib,
            "--params",
            &params_file,
            "--prefix",
            "demo",
            "--out",
            &out_s,
        ],
    );
    let status = p.wait_exit(Duration::from_secs(120));
    assert!(status.success(), "{}", p.seen.join("\n"));
    let text = p.seen.join("\n");
    assert!(text.contains("trajectory demo-e0: [0.."), "{text}");
    assert!(text.contains("wrote 3 skills"), "{text}");
    for (id, parent) in [
        ("demo-n0", None),
        ("demo-n1", Some("demo-n0")),
        ("demo-n2", Some("demo-n1")),
    ] {
        let bytes = std::fs::read(out.join(format!("{id}.cbor"))).unwrap();
        let def: SkillDef = skillbus_bus::codec::decode_unchecked(&bytes).unwrap();
        assert_eq!(def.parent.as_deref(), parent);
        let json: SkillDef =
            serde_json::from_str(&std::fs::read_to_string(out.join(format!("{id}.json"))).unwrap())
                .unwrap();
        assert_eq!(json, def);
    }
    assert!(out.join("tree.json").exists());
}

#[test]
fn cst_segment_help_shows_the_file_formats_and_a_bad_params_file_is_named() {
    let hub = Hub::new("cst-help");
    let mut help = hub.spawn("help", &["cst", "segment", "--help"]);
    assert!(help.wait_exit(Duration::from_secs(30)).success());
    let text = help.seen.join("\n");
    for needle in [
        "episode",
        "action_0",
        "reward",
        "final state",
        "noise_prior",
        "literal",
    ] {
        assert!(text.contains(needle), "{needle} missing from:\n{text}");
    }

    // A parameters file may give only what differs; an unknown reading is refused with the
    // file, line and column.
    let dir = tempfile::tempdir().unwrap();
    let (lib, _) = write_inputs(dir.path());
    let bad = dir.path().join("bad.json");
    std::fs::write(
        &bad,
        "{\n  \"noise_variance\": 25.0,\n  \"noise_prior\": \"flat\"\n}\n",
    )
    .unwrap();
    let demo = dir.path().join("d.cbor");
    std::fs::write(
        &demo,
        skillbus_bus::codec::encode(&demos("demo")[0]).unwrap(),
    )
    .unwrap();
    let (bad_s, demo_s) = (bad.display().to_string(), demo.display().to_string());
    let mut p = hub.spawn(
        "cli",
        &[
            "cst",
            "segment",
            &demo_s,
            "--library",
            &lib,
            "--params",
            &bad_s,
        ],
    );
    assert!(!p.wait_exit(Duration::from_secs(30)).success());
    let text = p.seen.join("\n");
    assert!(text.contains("bad.json"), "{text}");
    assert!(text.contains("line 3"), "{text}");
    assert!(text.contains("flat"), "{text}");
}
