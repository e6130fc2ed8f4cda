//! Tidy checks of the source tree: every file opens with a `//!` line, and algorithm modules do
//! no I/O (DESIGN.md §2 rule 1: they never import zenoh or tokio).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// Crate directories whose code is scanned.
const SCANNED: &[&str] = &[
    "src",
    "bus",
    "sim",
    "agents",
    "dashboards",
    "tests",
    "examples",
];

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let p = e.path();
        let name = e.file_name();
        if name == "target" || name.to_string_lossy().starts_with('.') {
            continue;
        }
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

fn all_files() -> Vec<PathBuf> {
    let mut files = Vec::new();
    for d in SCANNED {
        rust_files(&Path::new(ROOT).join(d), &mut files);
    }
    files.sort();
    files
}

/// Whether `rel` (a path relative to the repo root) may touch the transport.
fn may_do_io(rel: &str) -> bool {
    let rel = rel.replace('\\', "/");
    let bus_transport = [
        "bus/src/session.rs",
        "bus/src/error.rs",
        "bus/src/presence.rs",
        "bus/src/endpoints/",
        "bus/src/env/remote.rs",
        "bus/src/env/serve.rs",
        "bus/src/record",
        "bus/benches/",
        "bus/tests/",
    ];
    rel.starts_with("src/")
        || rel.starts_with("tests/")
        || rel.starts_with("dashboards/")
        || rel.starts_with("examples/")
        || bus_transport.iter().any(|p| rel.starts_with(p))
        || rel.ends_with("/service.rs")
        || rel.contains("/service/")
}

/// The first line of `text` that uses zenoh or tokio, if any.
fn io_use(text: &str) -> Option<(usize, String)> {
    text.lines().enumerate().find_map(|(i, line)| {
        let code = line.split("//").next().unwrap_or("");
        let hit = [
            "zenoh::",
            "tokio::",
            "use zenoh",
            "use tokio",
            "zenoh ::",
            "extern crate zenoh",
            "extern crate tokio",
        ]
        .iter()
        .any(|pat| code.contains(pat));
        hit.then(|| (i + 1, line.trim().to_owned()))
    })
}

fn opens_with_doc_line(text: &str) -> bool {
    text.lines()
        .find(|l| !l.trim().is_empty())
        .is_some_and(|l| l.trim_start().starts_with("//!"))
}

#[test]
fn every_source_file_opens_with_a_doc_line() {
    let missing: Vec<String> = all_files()
        .into_iter()
        .filter(|p| !opens_with_doc_line(&std::fs::read_to_string(p).unwrap()))
        .map(|p| p.strip_prefix(ROOT).unwrap().display().to_string())
        .collect();
    assert!(
        missing.is_empty(),
        "files without a `//!` first line: {missing:#?}"
    );
}

#[test]
fn algorithm_modules_do_no_io() {
    let mut offenders = Vec::new();
    for p in all_files() {
        let rel = p.strip_prefix(ROOT).unwrap().display().to_string();
        if may_do_io(&rel) {
            continue;
        }
        if let Some((line, text)) = io_use(&std::fs::read_to_string(&p).unwrap()) {
            offenders.push(format!("{rel}:{line}: {text}"));
        }
    }
    assert!(
        offenders.is_empty(),
        "algorithm modules importing zenoh/tokio (only bus transport and service modules may): {offenders:#?}"
    );
}

#[test]
fn algorithm_crates_depend_on_the_bus_without_its_transport() {
    for krate in ["sim", "agents/learn", "dashboards"] {
        let manifest =
            std::fs::read_to_string(Path::new(ROOT).join(krate).join("Cargo.toml")).unwrap();
        for dep in ["zenoh", "tokio"] {
            assert!(
                !manifest.lines().any(|l| l.trim_start().starts_with(dep)),
                "{krate}/Cargo.toml depends on {dep}"
            );
        }
    }
    let root = std::fs::read_to_string(Path::new(ROOT).join("Cargo.toml")).unwrap();
    assert!(root.contains(r#"skillbus-bus = { path = "bus", default-features = false }"#));
}

#[test]
fn the_checks_can_fail() {
    assert!(io_use("//! x\nuse zenoh::Wait;\n").is_some());
    assert!(io_use("fn f() { tokio::spawn(x) }").is_some());
    assert!(io_use("// zenoh::Wait is mentioned in a comment only").is_none());
    assert!(!may_do_io("sim/src/pinball/physics.rs"));
    assert!(!may_do_io("bus/src/msg/env.rs"));
    assert!(may_do_io("agents/library/src/service.rs"));
    assert!(!opens_with_doc_line("use std::fmt;\n//! late\n"));
    assert!(opens_with_doc_line("\n//! first\n"));
}
