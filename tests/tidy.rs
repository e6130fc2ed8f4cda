//! Tidy checks of the source tree: every file opens with a `//!` line, and algorithm crates do
//! no I/O (DESIGN.md §2 rule 1): no zenoh or tokio in their code nor in their `cargo tree`.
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

/// The workspace's crates that do I/O on the bus: the transport, the services, the skill
/// store, the recorder, the live dashboard, and the CLI. Every other member is an algorithm crate (or the wire contract) and must
/// not have zenoh or tokio anywhere in its dependency tree.
const TRANSPORT_CRATES: &[&str] = &[
    "skillbus",
    "skillbus-bus",
    "skillbus-services",
    "skillbus-library",
    "skillbus-record",
    "skillbus-dash",
    "skillbus-test-support",
];

/// Directories of the crates in [`TRANSPORT_CRATES`] (and the test and example trees).
const TRANSPORT_DIRS: &[&str] = &[
    "src/",
    "tests/",
    "examples/",
    "bus/transport/",
    "agents/services/",
    "agents/library/",
    "bus/record/",
    "dashboards/live/",
];

/// Whether `rel` (a path relative to the repo root) may touch the transport.
fn may_do_io(rel: &str) -> bool {
    let rel = rel.replace('\\', "/");
    TRANSPORT_DIRS.iter().any(|d| rel.starts_with(d))
}

/// What `cargo ARGS` prints in the repository (the cargo running the tests).
fn cargo(args: &[&str]) -> String {
    let out = std::process::Command::new(std::env::var("CARGO").unwrap_or("cargo".into()))
        .args(args)
        .current_dir(ROOT)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "cargo {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

/// The workspace members' package names, from `cargo metadata`.
fn workspace_packages() -> Vec<String> {
    let json = cargo(&[
        "metadata",
        "--no-deps",
        "--format-version",
        "1",
        "--offline",
    ]);
    let meta: serde_json::Value = serde_json::from_str(&json).unwrap();
    meta["packages"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["name"].as_str().unwrap().to_owned())
        .collect()
}

/// The zenoh or tokio packages in `krate`'s dependency tree (normal, build and dev edges, every
/// feature), by `cargo tree`.
fn transport_in_tree(krate: &str) -> Vec<String> {
    let tree = cargo(&[
        "tree",
        "--offline",
        "--all-features",
        "-e",
        "normal,build,dev",
        "--prefix",
        "none",
        "-p",
        krate,
    ]);
    let mut hits: Vec<String> = tree
        .lines()
        .filter_map(|l| l.split_whitespace().next())
        .filter(|name| *name == "tokio" || *name == "zenoh" || name.starts_with("zenoh-"))
        .map(str::to_owned)
        .collect();
    hits.sort();
    hits.dedup();
    hits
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
fn algorithm_crates_have_no_transport_in_their_dependency_tree() {
    let packages = workspace_packages();
    for t in TRANSPORT_CRATES {
        assert!(
            packages.iter().any(|p| p == t),
            "{t} is not a workspace member"
        );
    }
    let mut offenders = Vec::new();
    let algorithm: Vec<&String> = packages
        .iter()
        .filter(|p| !TRANSPORT_CRATES.contains(&p.as_str()))
        .collect();
    assert!(algorithm.len() >= 8, "algorithm crates: {algorithm:?}");
    for krate in algorithm {
        let hits = transport_in_tree(krate);
        if !hits.is_empty() {
            offenders.push(format!("{krate}: {hits:?}"));
        }
    }
    assert!(
        offenders.is_empty(),
        "algorithm crates with the transport in `cargo tree` (depend on skillbus-wire, not skillbus-bus): {offenders:#?}"
    );
}

#[test]
fn the_checks_can_fail() {
    assert!(io_use("//! x\nuse zenoh::Wait;\n").is_some());
    assert!(io_use("fn f() { tokio::spawn(x) }").is_some());
    assert!(io_use("// zenoh::Wait is mentioned in a comment only").is_none());
    assert!(!may_do_io("sim/src/pinball/physics.rs"));
    assert!(!may_do_io("bus/wire/src/msg/env.rs"));
    assert!(!may_do_io("agents/cst/src/pipeline.rs"));
    assert!(may_do_io("agents/library/src/service.rs"));
    assert!(may_do_io("agents/services/src/cst/stream.rs"));
    // The dependency-tree check sees the transport where it is.
    assert!(transport_in_tree("skillbus-bus").contains(&"zenoh".to_owned()));
    assert!(transport_in_tree("skillbus-wire").is_empty());
    assert!(!opens_with_doc_line("use std::fmt;\n//! late\n"));
    assert!(opens_with_doc_line("\n//! first\n"));
}

/// The paths named in backquotes in `text`: a backquoted span without spaces that starts with a
/// top-level directory of the repository (key expressions such as `sim/{env}/spec` are not
/// paths: they hold `{`, `*` or `?`).
fn named_paths(text: &str) -> Vec<String> {
    const TOP: &[&str] = &[
        "src/",
        "bus/",
        "sim/",
        "agents/",
        "dashboards/",
        "tests/",
        "examples/",
        "docs/",
        "scripts/",
    ];
    text.split('`')
        .skip(1)
        .step_by(2)
        .filter(|span| !span.contains([' ', '{', '*', '?']))
        .filter(|span| TOP.iter().any(|t| span.starts_with(t)))
        .map(|span| span.trim_end_matches(['.', ',', ':']).to_owned())
        .collect()
}

#[test]
fn architecture_names_existing_paths_and_every_crate() {
    let text = std::fs::read_to_string(Path::new(ROOT).join("ARCHITECTURE.md")).unwrap();
    let missing: Vec<String> = named_paths(&text)
        .into_iter()
        .filter(|p| !Path::new(ROOT).join(p).exists())
        .collect();
    assert!(
        missing.is_empty(),
        "ARCHITECTURE.md names paths that do not exist: {missing:#?}"
    );
    let unnamed: Vec<String> = workspace_packages()
        .into_iter()
        .filter(|p| !text.contains(&format!("**{p}**")))
        .collect();
    assert!(
        unnamed.is_empty(),
        "workspace crates without a paragraph in ARCHITECTURE.md: {unnamed:#?}"
    );
}

#[test]
fn the_architecture_check_can_fail() {
    let paths =
        named_paths("`agents/nowhere/src/x.rs`, `cargo tree`, `sim/{env}/spec`, `src/main.rs`");
    assert_eq!(paths, vec!["agents/nowhere/src/x.rs", "src/main.rs"]);
    assert!(!Path::new(ROOT).join(&paths[0]).exists());
}
