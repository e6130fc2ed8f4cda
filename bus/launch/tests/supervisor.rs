//! The supervisor in process, over `/bin/sh` children: jobs that finish end the run, a failing
//! job fails it, a crashing service is restarted until it gives up, a signal stops all, and a
//! job `after` another starts once that one has finished (never when it failed).
#![allow(clippy::unwrap_used)]

use std::path::PathBuf;
use std::sync::mpsc;
use std::time::{Duration, Instant};

use skillbus_launch::{Manifest, Outcome, Supervisor};

/// A supervisor whose children run `sh -c SCRIPT sh --instance NAME RUN…`: the script sees the
/// process's name as `$2` and its `run` from `$3` on.
fn supervisor(manifest: &str, script: &str) -> Supervisor {
    let m = Manifest::parse(manifest, "test.toml", PathBuf::new()).unwrap();
    let base = vec!["-c".to_owned(), script.to_owned(), "sh".to_owned()];
    Supervisor::new("/bin/sh".into(), base, m.processes, m.dir)
}

#[test]
fn the_run_ends_when_every_job_has_finished() {
    let m = "[[process]]\nname = \"svc\"\nrun = [\"60\"]\n\
             [[process]]\nname = \"job\"\nkind = \"job\"\nrun = [\"0\"]\n";
    let (_tx, rx) = mpsc::channel();
    let started = Instant::now();
    let outcome = supervisor(m, "exec sleep $3").run(rx).unwrap();
    assert_eq!(outcome, Outcome::Success);
    // The service was stopped, not waited for.
    assert!(started.elapsed() < Duration::from_secs(30));
}

#[test]
fn a_failed_job_that_is_not_restarted_fails_the_run() {
    let m = "[[process]]\nname = \"job\"\nkind = \"job\"\nrestart = \"never\"\nrun = [\"3\"]\n";
    let (_tx, rx) = mpsc::channel();
    assert_eq!(supervisor(m, "exit $3").run(rx).unwrap(), Outcome::Failure);
}

#[test]
fn a_crashing_service_is_restarted_then_given_up() {
    let m = "[[process]]\nname = \"svc\"\nmax_restarts = 1\nrun = [\"1\"]\n";
    let (_tx, rx) = mpsc::channel();
    let started = Instant::now();
    assert_eq!(supervisor(m, "exit $3").run(rx).unwrap(), Outcome::Failure);
    // One restart, after the first backoff (half a second).
    assert!(started.elapsed() >= Duration::from_millis(500));
}

#[test]
fn a_signal_stops_every_process() {
    let m =
        "[[process]]\nname = \"a\"\nrun = [\"60\"]\n[[process]]\nname = \"b\"\nrun = [\"60\"]\n";
    let (tx, rx) = mpsc::channel();
    let signal = std::thread::spawn(move || {
        std::thread::sleep(Duration::from_millis(300));
        tx.send(()).unwrap();
    });
    let started = Instant::now();
    assert_eq!(
        supervisor(m, "exec sleep $3").run(rx).unwrap(),
        Outcome::Success
    );
    assert!(started.elapsed() < Duration::from_secs(10));
    signal.join().unwrap();
}

#[test]
fn a_program_that_cannot_start_is_named() {
    let m = Manifest::parse(
        "[[process]]\nname = \"x\"\nrun = [\"y\"]\n",
        "t",
        PathBuf::new(),
    )
    .unwrap();
    let s = Supervisor::new("/nonexistent/program".into(), vec![], m.processes, m.dir);
    let (_tx, rx) = mpsc::channel();
    let e = s.run(rx).unwrap_err();
    assert_eq!(e.to_string(), "starting x");
}

#[test]
fn a_job_after_another_starts_when_it_has_finished() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("order");
    // Each job appends "start NAME" and, after its run's seconds, "end NAME".
    let script = format!(
        "echo start $2 >> {0}; sleep $3; echo end $2 >> {0}",
        log.display()
    );
    let m = "[[process]]\nname = \"first\"\nkind = \"job\"\nrun = [\"0.5\"]\n\
             [[process]]\nname = \"second\"\nkind = \"job\"\nafter = [\"first\"]\nrun = [\"0\"]\n\
             [[process]]\nname = \"free\"\nkind = \"job\"\nrun = [\"0\"]\n";
    let (_tx, rx) = mpsc::channel();
    assert_eq!(supervisor(m, &script).run(rx).unwrap(), Outcome::Success);
    let text = std::fs::read_to_string(&log).unwrap();
    let at = |line: &str| text.lines().position(|l| l == line).unwrap();
    assert!(at("end first") < at("start second"), "{text}");
    // Without `after`, a job starts at once.
    assert!(at("start free") < at("end first"), "{text}");
}

#[test]
fn a_job_after_a_failed_one_never_starts() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("started");
    let script = format!("echo $2 >> {}; exit $3", log.display());
    let m = "[[process]]\nname = \"bad\"\nkind = \"job\"\nrestart = \"never\"\nrun = [\"1\"]\n\
             [[process]]\nname = \"next\"\nkind = \"job\"\nafter = [\"bad\"]\nrun = [\"0\"]\n";
    let (_tx, rx) = mpsc::channel();
    assert_eq!(supervisor(m, &script).run(rx).unwrap(), Outcome::Failure);
    assert_eq!(std::fs::read_to_string(&log).unwrap(), "bad\n");
}
