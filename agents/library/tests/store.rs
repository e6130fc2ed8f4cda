//! The store's semantics without the bus: append-only versions, duplicates and conflicts,
//! retirement, listings and paging, applicability, trees, reopening, locking, and replication by
//! applying another store's log.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use skillbus_bus::msg::{EnvSpec, LogEntry};
use skillbus_library::params::{ApplicableQuery, Filter, Page};
use skillbus_library::synth::{pinball_spec, skill, skill_at};
use skillbus_library::{LibraryError, Origin, Reader, Store};

fn open(dir: &tempfile::TempDir, name: &str) -> Store {
    let mut s = Store::open(&dir.path().join(name)).unwrap();
    s.register_env("pinball", pinball_spec()).unwrap();
    s
}

fn ids(page: &skillbus_bus::msg::SkillPage) -> Vec<String> {
    page.skills.iter().map(|r| r.skill.id.clone()).collect()
}

#[test]
fn versions_are_appended_never_overwritten() {
    let dir = tempfile::tempdir().unwrap();
    let mut store = open(&dir, "a.db");
    let r = store.reader().unwrap();
    assert!(!store.put(skill("reach", 1), Origin::Bus).unwrap().duplicate);
    assert!(!store.put(skill("reach", 2), Origin::Bus).unwrap().duplicate);
    // The same version again is a duplicate (a retry), not a new row.
    assert!(store.put(skill("reach", 2), Origin::Bus).unwrap().duplicate);
    // The same version with other content is refused.
    let mut other = skill("reach", 2);
    other.name = "changed".into();
    let err = store.put(other, Origin::Bus).unwrap_err();
    assert!(
        matches!(&err, LibraryError::Rejected(r) if r.kind() == "version_conflict"),
        "{err}"
    );
    assert!(err.to_string().contains("publish version 3"), "{err}");
    // Version 0 on an acknowledged write: the next one; on an announcement: refused.
    let s = store.put(skill("reach", 0), Origin::Put).unwrap();
    assert_eq!(s.version, 3);
    assert!(store.put(skill("reach", 0), Origin::Bus).is_err());

    assert_eq!(r.get("reach", None).unwrap().skill.version, 3);
    assert_eq!(r.get("reach", Some(1)).unwrap().skill, skill("reach", 1));
    let v: Vec<u32> = r
        .versions("reach")
        .unwrap()
        .skills
        .iter()
        .map(|x| x.skill.version)
        .collect();
    assert_eq!(v, [1, 2, 3]);
    assert!(matches!(
        r.get("reach", Some(9)),
        Err(LibraryError::NotFound { .. })
    ));
    assert_eq!(r.integrity_check().unwrap(), ["ok"]);
}

#[test]
fn unknown_envs_and_invalid_skills_are_not_stored() {
    let dir = tempfile::tempdir().unwrap();
    let mut store = Store::open(&dir.path().join("a.db")).unwrap();
    let err = store.put(skill("a", 1), Origin::Bus).unwrap_err();
    assert!(err.to_string().contains("unknown env pinball"), "{err}");
    store.register_env("pinball", pinball_spec()).unwrap();
    let mut bad = skill("a", 1);
    bad.initiation.weights[4] = f64::NAN;
    let results = store
        .put_batch(vec![(bad, Origin::Bus), (skill("b", 1), Origin::Bus)])
        .unwrap();
    assert!(
        results[0].is_err() && results[1].is_ok(),
        "one bad write does not sink the batch"
    );
    let r = store.reader().unwrap();
    assert_eq!(r.stats().unwrap().versions, 1);
}

#[test]
fn retired_skills_leave_listings_keep_history_and_return_with_a_new_version() {
    let dir = tempfile::tempdir().unwrap();
    let mut store = open(&dir, "a.db");
    let r = store.reader().unwrap();
    store.put(skill("a", 1), Origin::Bus).unwrap();
    store.put(skill("b", 1), Origin::Bus).unwrap();
    let state = ApplicableQuery {
        state: vec![0.5, 0.5, 0.0, 0.0],
        abstraction: None,
        tag: None,
        limit: 10,
    };
    assert_eq!(r.applicable("pinball", &state).unwrap().skills.len(), 2);
    let ret = store.retire("a", None, Origin::Bus).unwrap();
    assert_eq!((ret.up_to, ret.duplicate), (1, false));
    assert!(store.retire("a", None, Origin::Bus).unwrap().duplicate);
    assert_eq!(
        ids(&r.list(&Filter::default(), &Page::default()).unwrap()),
        ["b"]
    );
    let all = Filter {
        retired: true,
        ..Filter::default()
    };
    assert_eq!(ids(&r.list(&all, &Page::default()).unwrap()), ["a", "b"]);
    assert!(r.get("a", None).unwrap().retired);
    assert_eq!(r.applicable("pinball", &state).unwrap().skills.len(), 1);
    store.put(skill("a", 2), Origin::Bus).unwrap();
    assert!(!r.get("a", None).unwrap().retired);
    assert_eq!(r.applicable("pinball", &state).unwrap().skills.len(), 2);
    assert!(store.retire("nope", None, Origin::Bus).is_err());
}

#[test]
fn listings_filter_and_page_with_a_cursor() {
    let dir = tempfile::tempdir().unwrap();
    let mut store = open(&dir, "a.db");
    for i in 0..25 {
        let mut s = skill(&format!("s{i:02}"), 1);
        s.tags = vec![if i % 2 == 0 { "even" } else { "odd" }.into()];
        if i > 0 {
            s.parent = Some("s00".into());
        }
        if i % 5 == 0 {
            s.abstraction.name = "five".into();
        }
        store.put(s, Origin::Bus).unwrap();
    }
    let r = store.reader().unwrap();
    let mut page = Page {
        limit: 10,
        ..Page::default()
    };
    let mut seen = Vec::new();
    loop {
        let p = r.list(&Filter::default(), &page).unwrap();
        assert_eq!(p.total, 25);
        seen.extend(ids(&p));
        match p.next {
            Some(c) => page.after = Some(skillbus_library::params::decode_cursor(&c).unwrap()),
            None => break,
        }
    }
    assert_eq!(seen.len(), 25);
    assert!(seen.windows(2).all(|w| w[0] < w[1]));
    let even = Filter {
        tag: Some("even".into()),
        ..Filter::default()
    };
    assert_eq!(r.list(&even, &Page::default()).unwrap().total, 13);
    let five = Filter {
        abstraction: Some("five".into()),
        tag: Some("odd".into()),
        ..Filter::default()
    };
    assert_eq!(
        ids(&r.list(&five, &Page::default()).unwrap()),
        ["s05", "s15"]
    );
    let kids = Filter {
        parent: Some("s00".into()),
        ..Filter::default()
    };
    assert_eq!(r.list(&kids, &Page::default()).unwrap().total, 24);
    let offset = Page {
        limit: 3,
        offset: 22,
        after: None,
    };
    assert_eq!(
        ids(&r.list(&Filter::default(), &offset).unwrap()),
        ["s22", "s23", "s24"]
    );
}

#[test]
fn applicable_is_best_first_and_checks_the_state() {
    let dir = tempfile::tempdir().unwrap();
    let mut store = open(&dir, "a.db");
    store
        .put(skill_at("wide", 1, &[0.5; 4], 0.5), Origin::Bus)
        .unwrap();
    store
        .put(skill_at("tight", 1, &[0.5; 4], 0.1), Origin::Bus)
        .unwrap();
    store
        .put(skill_at("far", 1, &[0.1; 4], 0.05), Origin::Bus)
        .unwrap();
    let r = store.reader().unwrap();
    let q = ApplicableQuery {
        state: vec![0.5, 0.5, 0.0, 0.0],
        abstraction: None,
        tag: None,
        limit: 10,
    };
    let a = r.applicable("pinball", &q).unwrap();
    let got: Vec<_> = a
        .skills
        .iter()
        .map(|s| s.record.skill.id.as_str())
        .collect();
    assert_eq!(got, ["wide", "tight"]);
    assert!(a.skills[0].score > a.skills[1].score);
    assert_eq!((a.candidates, a.accepted), (3, 2));
    let short = ApplicableQuery {
        state: vec![0.5],
        ..q
    };
    let err = r.applicable("pinball", &short).unwrap_err().to_string();
    assert!(
        err.contains("1 inputs") && err.contains("4 state variables"),
        "{err}"
    );
    let none = r.applicable("nowhere", &short).unwrap();
    assert_eq!((none.candidates, none.skills.len()), (0, 0));
}

#[test]
fn trees_follow_parent_links() {
    let dir = tempfile::tempdir().unwrap();
    let mut store = open(&dir, "a.db");
    for (id, parent) in [
        ("root", None),
        ("b", Some("root")),
        ("a", Some("root")),
        ("c", Some("a")),
        ("x", None),
    ] {
        let mut s = skill(id, 1);
        s.parent = parent.map(str::to_owned);
        store.put(s, Origin::Bus).unwrap();
    }
    let r = store.reader().unwrap();
    assert_eq!(
        ids(&r.tree("root", false).unwrap()),
        ["root", "a", "b", "c"]
    );
    assert_eq!(ids(&r.tree("a", false).unwrap()), ["a", "c"]);
    assert_eq!(
        ids(&r.forest("pinball", 100).unwrap()),
        ["root", "x", "a", "b", "c"]
    );
    assert!(r.tree("missing", false).is_err());
}

#[test]
fn reopening_keeps_everything_and_a_second_writer_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("a.db");
    let id;
    {
        let mut store = open(&dir, "a.db");
        id = store.store_id().to_owned();
        store.put(skill("a", 1), Origin::Bus).unwrap();
        let err = Store::open(&path).unwrap_err();
        assert!(matches!(err, LibraryError::Locked { .. }), "{err}");
        // A read-only view opens beside the writer.
        assert_eq!(Reader::open(&path).unwrap().stats().unwrap().versions, 1);
    }
    let store = Store::open(&path).unwrap();
    assert_eq!(store.store_id(), id);
    let nested = Store::open(&dir.path().join("new/dir/lib.db")).unwrap();
    assert_ne!(nested.store_id(), id, "every database has its own store id");
    let r = store.reader().unwrap();
    let q = ApplicableQuery {
        state: vec![0.5, 0.5, 0.0, 0.0],
        abstraction: None,
        tag: None,
        limit: 10,
    };
    assert_eq!(
        r.applicable("pinball", &q).unwrap().skills.len(),
        1,
        "index reloaded"
    );
    let journal: String = rusqlite_journal_mode(&path);
    assert_eq!(journal, "wal");
}

fn rusqlite_journal_mode(path: &std::path::Path) -> String {
    // The journal mode is persistent in the file: any connection sees it.
    let r = Reader::open(path).unwrap();
    drop(r);
    let bytes = std::fs::read(path).unwrap();
    // Header bytes 18 and 19 are 2 for WAL.
    if bytes[18] == 2 && bytes[19] == 2 {
        "wal".into()
    } else {
        "other".into()
    }
}

#[test]
fn a_replica_converges_by_applying_the_log() {
    let dir = tempfile::tempdir().unwrap();
    let mut a = open(&dir, "a.db");
    let mut b = open(&dir, "b.db");
    a.put(skill("x", 1), Origin::Bus).unwrap();
    a.put(skill("x", 2), Origin::Bus).unwrap();
    a.put(skill("y", 1), Origin::Bus).unwrap();
    a.retire("y", None, Origin::Bus).unwrap();
    b.put(skill("x", 1), Origin::Bus).unwrap(); // b had one of them already
    let ra = a.reader().unwrap();
    let page = ra.log_after(0, 2).unwrap();
    assert!(page.more && page.entries.len() == 2);
    let applied = b.apply_log(&page).unwrap();
    assert_eq!((applied.versions, applied.duplicates), (1, 1));
    let cursor = b.peer_cursor(a.store_id()).unwrap();
    assert_eq!(cursor, page.entries[1].seq());
    let rest = ra.log_after(cursor, 100).unwrap();
    assert!(!rest.more);
    assert!(matches!(rest.entries.last(), Some(LogEntry::Retire { .. })));
    b.apply_log(&rest).unwrap();
    let rb = b.reader().unwrap();
    let all = Filter {
        retired: true,
        ..Filter::default()
    };
    let got = rb.list(&all, &Page::default()).unwrap();
    let want = ra.list(&all, &Page::default()).unwrap();
    assert_eq!(
        got.skills
            .iter()
            .map(|r| (&r.skill, r.retired))
            .collect::<Vec<_>>(),
        want.skills
            .iter()
            .map(|r| (&r.skill, r.retired))
            .collect::<Vec<_>>()
    );
    // Applying again changes nothing.
    let again = b.apply_log(&ra.log_after(0, 100).unwrap()).unwrap();
    assert_eq!((again.versions, again.retirements), (0, 0));
}

#[test]
fn env_specs_are_kept() {
    let dir = tempfile::tempdir().unwrap();
    let mut store = open(&dir, "a.db");
    let mut spec: EnvSpec = pinball_spec();
    spec.kind = "pinball-v2".into();
    store.register_env("pinball", spec.clone()).unwrap();
    let r = store.reader().unwrap();
    assert_eq!(r.env("pinball").unwrap().unwrap().spec, spec);
    assert_eq!(r.envs().unwrap().envs.len(), 1);
    assert!(store.register_env("bad/name", spec).is_err());
}

#[test]
fn replay_policies_are_kept_and_replicated() {
    let dir = tempfile::tempdir().unwrap();
    let mut a = open(&dir, "a.db");
    let mut with = skill("push", 1);
    with.replay = Some(skillbus_bus::msg::SplinePolicy {
        knots: vec![vec![0.1, -0.2, 0.3, 0.0], vec![0.15, -0.2, 0.31, 0.0]],
    });
    a.put(with.clone(), Origin::Bus).unwrap();
    a.put(skill("plain", 1), Origin::Bus).unwrap();
    let r = a.reader().unwrap();
    assert_eq!(r.get("push", None).unwrap().skill, with);
    assert_eq!(r.get("plain", None).unwrap().skill.replay, None);
    // Reopened, and in a replica built from the log, the spline is the same to the bit.
    drop(r);
    drop(a);
    let a = open(&dir, "a.db");
    assert_eq!(a.reader().unwrap().get("push", None).unwrap().skill, with);
    let mut b = open(&dir, "b.db");
    b.apply_log(&a.reader().unwrap().log_after(0, 100).unwrap())
        .unwrap();
    assert_eq!(b.reader().unwrap().get("push", None).unwrap().skill, with);
}
