//! A library store whose disk fills (a small tmpfs): writes are refused with a clear error,
//! nothing acknowledged is lost, and writing resumes once there is space again. Needs root to
//! mount; skips with a message otherwise.

use std::path::Path;
use std::process::Command;
use std::time::Duration;

use skillbus_library::Reader;
use skillbus_library::service::{ClientError, LibraryClient};
use skillbus_library::synth::{pinball_spec, skill};

use crate::support::{Hub, WAIT, eventually};

/// A tmpfs of `size` on `dir`, unmounted on drop.
struct Tmpfs<'a>(&'a Path);

impl<'a> Tmpfs<'a> {
    fn mount(dir: &'a Path, size: &str) -> Option<Tmpfs<'a>> {
        let opts = format!("size={size}");
        let ok = Command::new("mount")
            .args(["-t", "tmpfs", "-o", &opts, "tmpfs"])
            .arg(dir)
            .status()
            .is_ok_and(|s| s.success());
        if !ok {
            eprintln!("SKIPPED: cannot mount a tmpfs here (needs root)");
        }
        ok.then_some(Tmpfs(dir))
    }

    fn resize(&self, size: &str) {
        let opts = format!("remount,size={size}");
        let ok = Command::new("mount")
            .args(["-o", &opts])
            .arg(self.0)
            .status();
        assert!(ok.is_ok_and(|s| s.success()), "remount");
    }
}

impl Drop for Tmpfs<'_> {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(self.0).status();
    }
}

#[test]
fn a_full_disk_refuses_writes_loses_nothing_and_recovers() {
    let dir = tempfile::tempdir().unwrap();
    let Some(disk) = Tmpfs::mount(dir.path(), "600k") else {
        return;
    };
    let db = dir.path().join("lib.db");
    let hub = Hub::new("full-disk");
    let db_arg = db.display().to_string();
    let mut store = hub.spawn(
        "store",
        &[
            "library",
            "serve",
            "--db",
            &db_arg,
            "--sync-interval",
            "0",
            "--no-fetch-specs",
        ],
    );
    store.wait_for_line("library serving", WAIT);
    let client = LibraryClient::new(&hub.bus, Duration::from_secs(5));
    eventually("the store", WAIT, || {
        client.stats().ok().filter(|s| s.len() == 1)
    });
    client.register_env("pinball", &pinball_spec()).unwrap();
    let mut acked = Vec::new();
    let refusal = loop {
        let id = format!("s{}", acked.len());
        match client.put(&skill(&id, 1)) {
            Ok(_) => acked.push(id),
            Err(e) => break e,
        }
        assert!(acked.len() < 5_000, "the disk never filled");
    };
    let why = refusal.to_string();
    assert!(
        matches!(refusal, ClientError::Refused { .. }) && why.contains("full"),
        "a clear refusal: {why}"
    );
    assert!(!acked.is_empty(), "some writes fitted");
    let stats = client.stats().unwrap();
    assert_eq!(
        stats[0].versions,
        acked.len() as u64,
        "the store still answers: {stats:?}"
    );
    // Space again: writing resumes.
    disk.resize("8m");
    let more = eventually("a write after space returned", WAIT, || {
        client.put(&skill("after-space", 1)).ok()
    });
    assert_eq!(more.version, 1);
    store.term();
    assert!(store.wait_exit(WAIT).success(), "{:?}", store.seen);
    let reader = Reader::open(&db).unwrap();
    assert_eq!(reader.integrity_check().unwrap(), ["ok"]);
    for id in acked
        .iter()
        .chain(std::iter::once(&"after-space".to_owned()))
    {
        assert!(
            reader.get(id, Some(1)).is_ok(),
            "acknowledged {id} is stored"
        );
    }
    eprintln!(
        "full disk: {} writes acknowledged before the refusal ({why}); all there after recovery",
        acked.len()
    );
}
