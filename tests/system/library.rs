//! The skill library store as a process: announcements and acknowledged writes persisted and
//! queried over the bus and the command line, every kind of bad input refused with its reason,
//! a replica catching up after downtime, acknowledged writes surviving SIGKILL, and the Python
//! client example.

use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use rand::{Rng, SeedableRng};
use skillbus_bus::endpoints::encoding_of;
use skillbus_bus::msg::{LogEntry, SkillDef, StateFeature};
use skillbus_bus::{Bus, Name};
use skillbus_library::Reader;
use skillbus_library::params::Filter;
use skillbus_library::service::LibraryClient;
use skillbus_library::synth::{pinball_spec, skill, skill_at};

use crate::support::{Hub, Proc, WAIT, eventually};

fn serve(hub: &Hub, name: &str, db: &Path, extra: &[&str]) -> Proc {
    let db = db.display().to_string();
    let mut args = vec![
        "library",
        "serve",
        "--db",
        db.as_str(),
        "--sync-interval",
        "0",
    ];
    args.extend_from_slice(extra);
    let mut p = hub.spawn(name, &args);
    p.wait_for_line("library serving", WAIT);
    p
}

/// Waits until `n` stores answer the hub.
fn stores(client: &LibraryClient, n: usize) -> Vec<skillbus_bus::msg::LibraryStats> {
    eventually(&format!("{n} stores to answer"), WAIT, || {
        client.stats().ok().filter(|s| s.len() == n)
    })
}

fn announce(bus: &Bus, def: &SkillDef) {
    let key = bus
        .keys()
        .skill(&Name::new("skill", def.id.as_str()).unwrap());
    bus.put(&key, def).unwrap();
}

/// Runs `skillbus <hub flags> args…` to completion and returns its output lines.
fn cli(hub: &Hub, args: &[&str]) -> Vec<String> {
    let mut p = hub.spawn(args[0], args);
    let status = p.wait_exit(Duration::from_secs(30));
    assert!(
        status.success(),
        "skillbus {args:?} failed:\n{}",
        p.seen.join("\n")
    );
    p.seen.clone()
}

#[test]
fn store_persists_announcements_and_answers_queries_and_the_cli() {
    let hub = Hub::new("library");
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("lib.db");
    // The store learns the env from its simulator.
    let mut sim = hub.spawn("sim", &["sim", "pinball", "--name", "pinball"]);
    sim.wait_for_line("serving Pinball", WAIT);
    let mut store = serve(&hub, "store", &db, &[]);
    let client = LibraryClient::new(&hub.bus, WAIT);
    stores(&client, 1);

    // An announcement (a learner's publish) and acknowledged writes.
    let mut root = skill_at("root", 1, &[0.5; 4], 0.5);
    root.tags = vec!["chain".into()];
    eventually("the announcement to be stored", WAIT, || {
        // Repeated until the store's subscription is routed here (a repeat is a duplicate).
        announce(&hub.bus, &root);
        client.get("root", None).ok()
    });
    let mut child = skill_at("child", 1, &[0.5; 4], 0.2);
    child.parent = Some("root".into());
    let ack = client.put(&child).unwrap();
    assert_eq!((ack.version, ack.duplicate), (1, false));
    assert!(
        client.put(&child).unwrap().duplicate,
        "a retry is a duplicate"
    );
    let mut next = child.clone();
    next.version = 0;
    next.name = "child, improved".into();
    assert_eq!(
        client.put(&next).unwrap().version,
        2,
        "version 0: the next one"
    );
    let far = skill_at("far", 1, &[0.05; 4], 0.05);
    client.put(&far).unwrap();

    assert_eq!(client.get("child", None).unwrap().skill.version, 2);
    assert_eq!(client.get("child", Some(1)).unwrap().skill, child);
    assert_eq!(client.versions("child").unwrap().skills.len(), 2);
    let tagged = client
        .list(
            &Filter {
                tag: Some("chain".into()),
                ..Filter::default()
            },
            &Default::default(),
        )
        .unwrap();
    assert_eq!(tagged.skills.len(), 1);
    let app = client
        .applicable("pinball", &[0.5, 0.5, 0.0, 0.0], &Filter::default(), 10)
        .unwrap();
    let order: Vec<_> = app
        .skills
        .iter()
        .map(|s| s.record.skill.id.as_str())
        .collect();
    assert_eq!(order, ["root", "child"], "best first");
    let tree = client.tree("root").unwrap();
    assert_eq!(tree.skills.len(), 2);

    // The command line, from another process.
    let ls = cli(&hub, &["skills", "ls"]);
    assert!(ls.iter().any(|l| l.starts_with("ID ")), "{ls:#?}");
    assert!(
        ls.iter()
            .any(|l| l.starts_with("child ") && l.contains(" 2 ")),
        "{ls:#?}"
    );
    let js = cli(&hub, &["skills", "ls", "--json", "--env", "pinball"]);
    let rows: Vec<serde_json::Value> = js
        .iter()
        .filter_map(|l| serde_json::from_str(l).ok())
        .collect();
    assert_eq!(rows.len(), 3, "{js:#?}");
    let show = cli(&hub, &["skills", "show", "child", "--version", "1"]);
    assert!(
        show.iter()
            .any(|l| l.starts_with("version") && l.contains("1 (stored: 1, 2)")),
        "{show:#?}"
    );
    let app = cli(
        &hub,
        &[
            "skills",
            "applicable",
            "--env",
            "pinball",
            "--state",
            "0.5,0.5,0,0",
        ],
    );
    let root_at = app.iter().position(|l| l.contains(" root ")).unwrap();
    let child_at = app.iter().position(|l| l.contains(" child ")).unwrap();
    assert!(root_at < child_at, "{app:#?}");
    let tree = cli(&hub, &["skills", "tree", "root"]);
    assert!(tree.iter().any(|l| l.contains("└── child v2")), "{tree:#?}");

    // Export, then import into a fresh store on another namespace: the same library.
    let file = dir.path().join("export.json");
    cli(&hub, &["skills", "retire", "far"]);
    cli(&hub, &["skills", "export", file.to_str().unwrap()]);
    let hub2 = Hub::new("library-import");
    let _store2 = serve(
        &hub2,
        "store2",
        &dir.path().join("copy.db"),
        &["--no-fetch-specs"],
    );
    let client2 = LibraryClient::new(&hub2.bus, WAIT);
    stores(&client2, 1);
    cli(&hub2, &["skills", "import", file.to_str().unwrap()]);
    let all = Filter {
        retired: true,
        ..Filter::default()
    };
    let a = client.list_all(&all).unwrap();
    let b = client2.list_all(&all).unwrap();
    let strip = |v: Vec<skillbus_bus::msg::SkillRecord>| {
        v.into_iter()
            .map(|r| (r.skill, r.retired))
            .collect::<Vec<_>>()
    };
    assert_eq!(strip(a), strip(b));
    assert_eq!(client2.versions("child").unwrap().skills.len(), 2);

    store.term();
    assert!(store.wait_exit(WAIT).success());
    assert_eq!(
        Reader::open(&db).unwrap().integrity_check().unwrap(),
        ["ok"]
    );
}

#[test]
fn every_kind_of_bad_input_is_refused_with_its_reason() {
    let hub = Hub::new("library-bad");
    let dir = tempfile::tempdir().unwrap();
    let _store = serve(
        &hub,
        "store",
        &dir.path().join("lib.db"),
        &["--no-fetch-specs"],
    );
    let client = LibraryClient::new(&hub.bus, WAIT);
    stores(&client, 1);
    // Unknown env: no simulator, nothing registered.
    let err = client.put(&skill("a", 1)).unwrap_err();
    assert!(err.to_string().contains("unknown env pinball"), "{err}");
    client.register_env("pinball", &pinball_spec()).unwrap();

    let mut cases: Vec<(&str, SkillDef, &str)> = Vec::new();
    let mut s = skill("nan", 1);
    s.policy.weights[0][2] = f64::NAN;
    cases.push(("non_finite", s, "policy weight 2 of action 0 is not finite"));
    let mut s = skill("inf", 1);
    s.initiation.weights[5] = f64::INFINITY;
    cases.push((
        "non_finite",
        s,
        "initiation classifier weight 5 is not finite",
    ));
    let mut s = skill("basis", 1);
    s.policy.weights[3].truncate(10);
    cases.push(("policy_shape", s, "action 3 have 10 entries"));
    let mut s = skill("cls", 1);
    s.initiation.weights.truncate(80);
    cases.push((
        "classifier_shape",
        s,
        "has 80 weights, degree 2 over 4 inputs needs 81",
    ));
    let mut s = skill("inputs", 1);
    s.initiation = skillbus_library::synth::ball_classifier(vec![(0.0, 1.0); 3], &[0.5; 3], 0.2);
    cases.push((
        "classifier_inputs",
        s,
        "takes 3 inputs but env pinball has 4",
    ));
    let mut s = skill("env", 1);
    s.env = "nowhere".into();
    cases.push(("unknown_env", s, "unknown env nowhere"));
    let mut s = skill("feat", 1);
    s.abstraction.features[1] = StateFeature::Diff(0, 7);
    cases.push(("abstraction", s, "reads state variable 7"));
    for (kind, def, reason) in &cases {
        let err = client.put(def).unwrap_err();
        let msg = err.refusal().unwrap_or_else(|| panic!("{kind}: {err}"));
        assert!(
            msg.contains(&format!("rejected ({kind})")) && msg.contains(reason),
            "{kind}: {msg}"
        );
    }
    // Once an announcement has arrived, the subscription is routed from here.
    eventually("a first announcement to be stored", WAIT, || {
        announce(&hub.bus, &skill("first", 1));
        client.get("first", None).ok()
    });
    // Undecodable bytes on the acknowledged path and on the announcement path.
    let put_key = hub.bus.keys().library_put();
    let err = hub
        .bus
        .query::<String, skillbus_bus::msg::PutAck>(&put_key, &"not a skill".to_owned(), WAIT)
        .unwrap_err();
    assert!(err.to_string().contains("invalid request"), "{err}");
    let garbage = hub
        .bus
        .keys()
        .skill(&Name::new("skill", "garbage").unwrap());
    hub.bus
        .put_raw(&garbage, vec![0xff, 0x00, 0x13], encoding_of::<SkillDef>())
        .unwrap();
    // Announcements of invalid skills are refused and counted too.
    let mut s = skill("nan2", 1);
    s.policy.weights[1][0] = f64::NEG_INFINITY;
    announce(&hub.bus, &s);
    let mut wrong_key = skill("elsewhere", 1);
    wrong_key.id = "other".into();
    let key = hub
        .bus
        .keys()
        .skill(&Name::new("skill", "elsewhere").unwrap());
    hub.bus.put(&key, &wrong_key).unwrap();
    announce(&hub.bus, &skill("zero", 0));

    // Still serving: a good skill is stored, and nothing bad was.
    assert_eq!(client.put(&skill("good", 1)).unwrap().version, 1);
    let st = eventually("every refusal counted", WAIT, || {
        let st = client.stats().ok()?.pop()?;
        let n = |k: &str| {
            st.rejected
                .iter()
                .find(|(x, _)| x == k)
                .map_or(0, |(_, n)| *n)
        };
        (n("undecodable") >= 2
            && n("non_finite") >= 3
            && n("key_mismatch") == 1
            && n("version") == 1)
            .then_some(st)
    });
    let n = |k: &str| {
        st.rejected
            .iter()
            .find(|(x, _)| x == k)
            .map_or(0, |(_, n)| *n)
    };
    for kind in [
        "policy_shape",
        "classifier_shape",
        "classifier_inputs",
        "abstraction",
    ] {
        assert_eq!(n(kind), 1, "{kind}: {:?}", st.rejected);
    }
    assert_eq!(n("unknown_env"), 2);
    assert_eq!(
        (st.skills, st.versions),
        (2, 2),
        "only the good skills are stored"
    );
    let listed = client.list_all(&Filter::default()).unwrap();
    assert_eq!(listed.len(), 2);
}

#[test]
fn a_replica_stores_the_same_skills_and_catches_up_after_downtime() {
    let hub = Hub::new("library-replica");
    let dir = tempfile::tempdir().unwrap();
    let (db_a, db_b) = (dir.path().join("a.db"), dir.path().join("b.db"));
    let _a = serve(&hub, "a", &db_a, &["--no-fetch-specs"]);
    let mut b = serve(&hub, "b", &db_b, &["--no-fetch-specs"]);
    let client = LibraryClient::new(&hub.bus, WAIT);
    stores(&client, 2);
    client.register_env("pinball", &pinball_spec()).unwrap();
    // Both stores persist announcements and acknowledged writes.
    client.put(&skill("y", 1)).unwrap();
    eventually("both stores to hold both skills", WAIT, || {
        announce(&hub.bus, &skill("x", 1));
        let st = client.stats().ok()?;
        (st.len() == 2 && st.iter().all(|s| s.versions == 2)).then_some(())
    });

    // B goes away; the library goes on.
    b.kill9();
    stores(&client, 1);
    client.put(&skill("x", 2)).unwrap();
    client.put(&skill("z", 1)).unwrap();
    announce(&hub.bus, &skill("w", 1));
    client.retire("y").unwrap();
    eventually("the writes to land on A", WAIT, || {
        let st = client.stats().ok()?;
        (st.len() == 1 && st[0].versions == 5 && st[0].retired == 1).then_some(())
    });

    // B comes back and catches up from A.
    let mut b = hub.spawn(
        "b2",
        &[
            "library",
            "serve",
            "--db",
            db_b.to_str().unwrap(),
            "--no-fetch-specs",
        ],
    );
    // At start, or when it meets A a moment later: "… 3 new versions, 1 retirements …".
    b.wait_for_line("3 new versions, 1 retirements", WAIT);
    let st = stores(&client, 2);
    for s in &st {
        assert_eq!((s.skills, s.versions, s.retired), (4, 5, 1), "{s:?}");
    }
    b.term();
    assert!(b.wait_exit(WAIT).success());
    let dump = |p: &Path| {
        let r = Reader::open(p).unwrap();
        let all = Filter {
            retired: true,
            ..Filter::default()
        };
        let latest = r.list(&all, &Default::default()).unwrap();
        let mut v: Vec<(String, u32, bool)> = Vec::new();
        for rec in latest.skills {
            for ver in r.versions(&rec.skill.id).unwrap().skills {
                v.push((ver.skill.id.clone(), ver.skill.version, rec.retired));
            }
        }
        v
    };
    assert_eq!(dump(&db_a), dump(&db_b));
    // Reads consolidate to the latest version across replicas.
    assert_eq!(client.get("x", None).unwrap().skill.version, 2);
}

#[test]
fn acknowledged_writes_survive_sigkill_of_the_store() {
    let hub = Hub::new("library-kill");
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("lib.db");
    let client = LibraryClient::new(&hub.bus, Duration::from_secs(2));
    let acked: Arc<Mutex<Vec<u32>>> = Arc::default();
    let stop = Arc::new(AtomicBool::new(false));
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(8);
    let started = Instant::now();
    let mut writer = None;
    let kills = 22;
    for cycle in 0..=kills {
        let mut store = serve(&hub, &format!("store{cycle}"), &db, &["--no-fetch-specs"]);
        if cycle == 0 {
            stores(&client, 1);
            client.register_env("pinball", &pinball_spec()).unwrap();
            let (client, acked, stop) = (client.clone(), acked.clone(), stop.clone());
            // Writes version after version, retrying each until a store acknowledges it.
            writer = Some(std::thread::spawn(move || {
                let mut v = 1;
                while !stop.load(Ordering::Relaxed) {
                    match client.put(&skill("durable", v)) {
                        Ok(ack) => {
                            assert_eq!(ack.version, v);
                            acked.lock().unwrap().push(v);
                            v += 1;
                        }
                        Err(_) => std::thread::sleep(Duration::from_millis(5)),
                    }
                }
            }));
        }
        if cycle == kills {
            // The last store stays up: let the writer get one more acknowledgement, then stop.
            let n = acked.lock().unwrap().len();
            eventually("a write after the last restart", WAIT, || {
                (acked.lock().unwrap().len() > n).then_some(())
            });
            stop.store(true, Ordering::Relaxed);
            writer.take().unwrap().join().unwrap();
            store.term();
            assert!(store.wait_exit(WAIT).success());
            break;
        }
        // Kill at a random moment of the write stream.
        let before = acked.lock().unwrap().len();
        eventually("the writer to reach the new store", WAIT, || {
            (acked.lock().unwrap().len() > before).then_some(())
        });
        std::thread::sleep(Duration::from_millis(rng.random_range(0..150)));
        store.kill9();
    }
    let acked = acked.lock().unwrap().clone();
    eprintln!(
        "{kills} kills in {:.1} s, {} acknowledged versions",
        started.elapsed().as_secs_f64(),
        acked.len()
    );
    assert!(
        acked.len() > kills,
        "the writer made progress through the kills"
    );
    let r = Reader::open(&db).unwrap();
    assert_eq!(r.integrity_check().unwrap(), ["ok"]);
    // Every acknowledged version is present, and the log holds them in order.
    let stored: Vec<u32> = r
        .log_after(0, 1_000_000)
        .unwrap()
        .entries
        .into_iter()
        .filter_map(|e| match e {
            LogEntry::Version { record, .. } if record.skill.id == "durable" => {
                Some(record.skill.version)
            }
            _ => None,
        })
        .collect();
    let max = *acked.last().unwrap();
    assert!(
        stored.windows(2).all(|w| w[1] == w[0] + 1),
        "in order: {stored:?}"
    );
    assert_eq!(stored.first(), Some(&1));
    assert!(
        stored.len() as u32 >= max,
        "every acknowledged version is stored"
    );
    for v in &acked {
        assert_eq!(
            r.get("durable", Some(*v)).unwrap().skill,
            skill("durable", *v)
        );
    }
}

#[test]
fn the_python_example_lists_and_asks_for_applicable_skills() {
    let python = crate::support::python();
    let hub = Hub::new("library-python");
    let dir = tempfile::tempdir().unwrap();
    let _store = serve(
        &hub,
        "store",
        &dir.path().join("lib.db"),
        &["--no-fetch-specs"],
    );
    let client = LibraryClient::new(&hub.bus, WAIT);
    stores(&client, 1);
    client.register_env("pinball", &pinball_spec()).unwrap();
    client.put(&skill_at("wide", 1, &[0.5; 4], 0.5)).unwrap();
    client.put(&skill_at("narrow", 1, &[0.5; 4], 0.1)).unwrap();
    client.put(&skill_at("far", 1, &[0.05; 4], 0.05)).unwrap();
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/python/library_client.py");
    let out = std::process::Command::new(&python)
        .arg(&script)
        .args(["--connect", &hub.locator, "--namespace", &hub.ns])
        .args([
            "--env",
            "pinball",
            "--state",
            "0.5,0.5,0,0",
            "--timeout",
            "15",
        ])
        .output()
        .unwrap_or_else(|e| panic!("cannot run {}: {e}", python.display()));
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "python failed:\n{stdout}\n{stderr}");
    let lines: Vec<&str> = stdout.lines().collect();
    for id in ["far", "narrow", "wide"] {
        assert!(
            lines.iter().any(|l| l.starts_with(&format!("skill {id} "))),
            "{stdout}"
        );
    }
    let wide = lines
        .iter()
        .position(|l| l.starts_with("applicable wide "))
        .expect(&stdout);
    let narrow = lines
        .iter()
        .position(|l| l.starts_with("applicable narrow "))
        .expect(&stdout);
    assert!(wide < narrow, "best first:\n{stdout}");
    assert!(
        !lines.iter().any(|l| l.starts_with("applicable far ")),
        "{stdout}"
    );
}
