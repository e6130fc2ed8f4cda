//! Security by configuration, with `examples/secure/` as they are: certificates made by its
//! `make-certs.sh` in a scratch folder, a library store behind mutual TLS with access control,
//! server-only TLS, and user/password authentication. Each case passes and fails as it should:
//! a client without the certificate (or the password) cannot join, a reader's skill never
//! reaches the store, a writer's does.

use std::path::{Path, PathBuf};
use std::process::Command;

use skillbus_bus::msg::{EnvEntry, SkillRecord};
use skillbus_library::export::Export;
use skillbus_library::synth::{pinball_spec, skill};

use crate::support::{Proc, WAIT, skillbus_binary, unique_namespace, well_known_port};

/// A scratch copy of `examples/secure/` with its certificates made.
fn lab() -> Option<tempfile::TempDir> {
    let dir = tempfile::tempdir().unwrap();
    let examples = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/secure");
    for entry in std::fs::read_dir(&examples).unwrap() {
        let path = entry.unwrap().path();
        if path.is_file() {
            std::fs::copy(&path, dir.path().join(path.file_name().unwrap())).unwrap();
        }
    }
    let made = Command::new("bash")
        .arg("make-certs.sh")
        .current_dir(dir.path())
        .output();
    match made {
        Ok(out) if out.status.success() => Some(dir),
        other => {
            eprintln!("SKIPPED: cannot make certificates (openssl?): {other:?}");
            None
        }
    }
}

/// `skillbus --namespace NS [--zenoh-config CONFIG] ARGS…` started in `dir`.
fn start(dir: &Path, name: &str, ns: &str, config: Option<&str>, args: &[&str]) -> Proc {
    let mut cmd = Command::new(skillbus_binary());
    cmd.current_dir(dir).args(["--namespace", ns]);
    if let Some(c) = config {
        cmd.args(["--zenoh-config", c]);
    }
    cmd.args(args);
    Proc::start(name, cmd, &[])
}

/// A store listening on `endpoint` with `config`.
fn store(dir: &Path, ns: &str, config: &str, endpoint: &str) -> Proc {
    let mut p = start(
        dir,
        "store",
        ns,
        Some(config),
        &[
            "--listen",
            endpoint,
            "library",
            "serve",
            "--db",
            "lib.db",
            "--no-fetch-specs",
        ],
    );
    p.wait_for_line("library serving", WAIT);
    p
}

/// A client command in client mode through `endpoint`: its exit status and output.
fn client(
    dir: &Path,
    ns: &str,
    config: Option<&str>,
    endpoint: &str,
    args: &[&str],
) -> (bool, String) {
    let mut all = vec!["--mode", "client", "--connect", endpoint];
    all.extend_from_slice(args);
    let mut p = start(dir, "client", ns, config, &all);
    let ok = p.wait_exit(WAIT * 2).success();
    (ok, p.seen.join("\n"))
}

/// An export file holding skill `id`.
fn export_of(dir: &Path, id: &str) -> PathBuf {
    let record = SkillRecord {
        skill: skill(id, 1),
        retired: false,
        stored_ms: 0,
    };
    let path = dir.join(format!("{id}.json"));
    let env = EnvEntry {
        name: "pinball".to_owned(),
        spec: pinball_spec(),
        updated_ms: 0,
    };
    std::fs::write(
        &path,
        Export::new(vec![env], vec![record]).to_json().unwrap(),
    )
    .unwrap();
    path
}

fn stats_line(dir: &Path, ns: &str, config: Option<&str>, endpoint: &str) -> (bool, String) {
    client(
        dir,
        ns,
        config,
        endpoint,
        &["skills", "ls", "--timeout", "3"],
    )
}

#[test]
fn mutual_tls_and_access_control_admit_only_named_writers() {
    let Some(lab) = lab() else {
        return;
    };
    let dir = lab.path();
    let ns = unique_namespace("mtls");
    let ep = format!("tls/127.0.0.1:{}", well_known_port());
    let mut s = store(dir, &ns, "store.json5", &ep);

    // The writer's skill is stored.
    let mine = export_of(dir, "written-by-learner");
    let (ok, out) = client(
        dir,
        &ns,
        Some("learner.json5"),
        &ep,
        &["skills", "import", mine.to_str().unwrap()],
    );
    assert!(ok, "{out}");
    // The reader can list skills but its write never reaches the store.
    let theirs = export_of(dir, "written-by-guest");
    let (ok, out) = client(
        dir,
        &ns,
        Some("guest.json5"),
        &ep,
        &["skills", "import", theirs.to_str().unwrap()],
    );
    assert!(!ok, "a reader's write is refused: {out}");
    let (ok, listed) = stats_line(dir, &ns, Some("guest.json5"), &ep);
    assert!(ok, "{listed}");
    assert!(listed.contains("written-by-learner"), "{listed}");
    assert!(!listed.contains("written-by-guest"), "{listed}");
    // Without a client certificate, or without TLS at all, a client cannot join.
    let (ok, out) = stats_line(dir, &ns, Some("tls-client.json5"), &ep);
    assert!(
        !ok && !out.contains("written-by-learner"),
        "no certificate: {out}"
    );
    let plain = ep.replace("tls/", "tcp/");
    let (ok, out) = stats_line(dir, &ns, None, &plain);
    assert!(
        !ok && !out.contains("written-by-learner"),
        "plain TCP: {out}"
    );
    s.term();
    assert!(s.wait_exit(WAIT).success());
}

#[test]
fn server_tls_needs_the_ca_and_passwords_must_match() {
    let Some(lab) = lab() else {
        return;
    };
    let dir = lab.path();
    let ns = unique_namespace("tls");
    let ep = format!("tls/127.0.0.1:{}", well_known_port());
    let mut s = store(dir, &ns, "tls-only.json5", &ep);
    let (ok, out) = stats_line(dir, &ns, Some("tls-client.json5"), &ep);
    assert!(ok, "with the CA: {out}");
    let (ok, out) = stats_line(dir, &ns, None, &ep);
    assert!(!ok, "without the CA the server is not trusted: {out}");
    s.term();
    assert!(s.wait_exit(WAIT).success());

    let ns = unique_namespace("password");
    let ep = format!("tcp/127.0.0.1:{}", well_known_port());
    let mut s = store(dir, &ns, "password-server.json5", &ep);
    let (ok, out) = stats_line(dir, &ns, Some("password-client.json5"), &ep);
    assert!(ok, "with the password: {out}");
    let wrong = dir.join("wrong.json5");
    std::fs::write(
        &wrong,
        r#"{ transport: { auth: { usrpwd: { user: "learner", password: "guess" } } } }"#,
    )
    .unwrap();
    let (ok, out) = stats_line(dir, &ns, Some("wrong.json5"), &ep);
    assert!(!ok, "a wrong password is refused: {out}");
    let (ok, out) = stats_line(dir, &ns, None, &ep);
    assert!(!ok, "no password is refused: {out}");
    s.term();
    assert!(s.wait_exit(WAIT).success());
}
