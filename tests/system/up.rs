//! `skillbus up`: starts a manifest's processes, prefixes their logs, exits when the jobs are done,
//! restarts crashed children with backoff, and stops everything in order on SIGTERM.

use std::time::Duration;

use crate::support::{Proc, WAIT, unique_namespace, well_known_port};

fn write_manifest(dir: &tempfile::TempDir, ns: &str, body: &str) -> String {
    let path = dir.path().join("manifest.toml");
    std::fs::write(&path, format!("[bus]\nnamespace = \"{ns}\"\n\n{body}")).unwrap();
    path.display().to_string()
}

fn up(manifest: &str, well_known: &str) -> Proc {
    let args = vec!["up".to_string(), manifest.to_string()];
    Proc::spawn("up", &args, &[("SKILLBUS_WELL_KNOWN", well_known)])
}

#[test]
fn up_runs_the_demo_and_exits_when_the_job_is_done() {
    let dir = tempfile::tempdir().unwrap();
    let ns = unique_namespace("up-demo");
    let manifest = write_manifest(
        &dir,
        &ns,
        r#"
[[process]]
name = "pinball"
run = ["sim", "pinball", "--config", "simple", "--name", "pinball"]

[[process]]
name = "agent"
kind = "job"
run = ["agent", "random", "--env", "pinball", "--episodes", "2", "--max-steps", "100"]
"#,
    );
    let mut up = up(&manifest, &format!("tcp/127.0.0.1:{}", well_known_port()));
    let status = up.wait_exit(Duration::from_secs(60));
    let out = up.seen.join("\n");
    assert!(status.success(), "{out}");
    assert!(
        up.seen
            .iter()
            .any(|l| l.trim_start().starts_with("agent |") && l.contains("cap")),
        "{out}"
    );
    assert!(up.seen.iter().any(|l| l.contains("pinball |")), "{out}");
    assert!(out.contains("stopped pinball"), "{out}");
}

#[test]
fn up_restarts_a_crashing_child_with_backoff_then_gives_up() {
    let dir = tempfile::tempdir().unwrap();
    let ns = unique_namespace("up-crash");
    let manifest = write_manifest(
        &dir,
        &ns,
        r#"
[[process]]
name = "lost"
kind = "job"
max_restarts = 2
run = ["agent", "random", "--env", "nowhere", "--wait", "0.1"]
"#,
    );
    let mut up = up(&manifest, &format!("tcp/127.0.0.1:{}", well_known_port()));
    let status = up.wait_exit(Duration::from_secs(60));
    let out = up.seen.join("\n");
    assert!(!status.success(), "{out}");
    assert_eq!(
        up.seen
            .iter()
            .filter(|l| l.contains("restarting in"))
            .count(),
        2,
        "{out}"
    );
    assert!(out.contains("giving up"), "{out}");
    assert!(
        out.contains("nothing answers on"),
        "the child's error is shown: {out}"
    );
}

#[test]
fn up_stops_children_in_reverse_order_on_sigterm() {
    let dir = tempfile::tempdir().unwrap();
    let ns = unique_namespace("up-term");
    let manifest = write_manifest(
        &dir,
        &ns,
        r#"
[[process]]
name = "first"
run = ["sim", "pinball", "--name", "one"]

[[process]]
name = "second"
run = ["sim", "pinball", "--name", "two"]
"#,
    );
    let mut up = up(&manifest, &format!("tcp/127.0.0.1:{}", well_known_port()));
    up.wait_for_line("second | ", WAIT);
    up.wait_for_line("serving Pinball", WAIT);
    up.term();
    let status = up.wait_exit(WAIT);
    let out = up.seen.join("\n");
    assert!(status.success(), "{out}");
    let second = out.find("stopped second").expect("second stopped");
    let first = out.find("stopped first").expect("first stopped");
    assert!(second < first, "reverse order: {out}");
}
