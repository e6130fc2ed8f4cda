//! The launch manifest (TOML): the bus and the processes to start, each with a host label.

use std::collections::HashSet;
use std::path::{Path, PathBuf};

use serde::Deserialize;
use skillbus_wire::Name;
use toml::Spanned;

use crate::error::{ManifestError, ManifestErrorKind};

/// A parsed manifest: what `skillbus up` starts.
#[derive(Debug, Clone)]
pub struct Manifest {
    pub bus: BusSection,
    pub processes: Vec<Process>,
    /// Directory relative paths in the manifest are resolved against.
    pub dir: PathBuf,
}

/// The `[bus]` section: how the processes join the bus (command-line flags win over it).
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BusSection {
    pub namespace: Option<String>,
    #[serde(default)]
    pub connect: Vec<String>,
    #[serde(default)]
    pub listen: Vec<String>,
    /// JSON5 Zenoh configuration (TLS, authentication, access control), relative to the manifest.
    pub zenoh_config: Option<PathBuf>,
}

/// What `up` does when a process exits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Restart {
    Always,
    OnFailure,
    Never,
}

/// A service runs until `up` stops; a job runs to completion, and `up` exits when every job of
/// its host has finished.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Kind {
    #[default]
    Service,
    Job,
}

/// One `[[process]]`.
#[derive(Debug, Clone)]
pub struct Process {
    /// Unique name: the log prefix and the instance name the process announces.
    pub name: String,
    /// Host label; `skillbus up --host LABEL` starts only that host's processes.
    pub host: String,
    /// The `skillbus` subcommand and its arguments.
    pub run: Vec<String>,
    pub kind: Kind,
    /// Default: `always` for services, `on-failure` for jobs.
    pub restart: Option<Restart>,
    /// Give up after this many quick consecutive restarts (a run shorter than 30 s).
    pub max_restarts: u32,
    /// Jobs of the same host that must have finished successfully before this one starts.
    pub after: Vec<String>,
}

/// The file as written, with the places of the values checked after parsing.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawManifest {
    #[serde(default)]
    bus: RawBus,
    #[serde(default, rename = "process")]
    processes: Vec<RawProcess>,
}

#[derive(Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawBus {
    namespace: Option<Spanned<String>>,
    #[serde(default)]
    connect: Vec<String>,
    #[serde(default)]
    listen: Vec<String>,
    zenoh_config: Option<PathBuf>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawProcess {
    name: Spanned<String>,
    #[serde(default = "default_host")]
    host: String,
    run: Spanned<Vec<String>>,
    #[serde(default)]
    kind: Kind,
    restart: Option<Restart>,
    #[serde(default = "default_max_restarts")]
    max_restarts: u32,
    #[serde(default)]
    after: Vec<Spanned<String>>,
}

fn default_host() -> String {
    "local".to_owned()
}

fn default_max_restarts() -> u32 {
    5
}

impl Process {
    /// The restart policy, the kind's default when the manifest names none.
    pub fn restart_policy(&self) -> Restart {
        self.restart.unwrap_or(match self.kind {
            Kind::Service => Restart::Always,
            Kind::Job => Restart::OnFailure,
        })
    }
}

impl Manifest {
    /// Parses a manifest; `origin` names it in errors (file path or "built-in default
    /// manifest"), `dir` is where its relative paths start.
    pub fn parse(text: &str, origin: &str, dir: PathBuf) -> Result<Manifest, ManifestError> {
        let error = |span: Option<std::ops::Range<usize>>, kind| ManifestError {
            file: origin.to_owned(),
            at: span.map(|s| line_col(text, s.start)),
            kind,
        };
        let raw: RawManifest = toml::from_str(text)
            .map_err(|e| error(e.span(), ManifestErrorKind::Toml(e.message().to_owned())))?;
        let mut names = HashSet::new();
        for p in &raw.processes {
            let span = Some(p.name.span());
            if !names.insert(p.name.get_ref().as_str()) {
                let kind = ManifestErrorKind::DuplicateName(p.name.get_ref().clone());
                return Err(error(span, kind));
            }
            Name::new("process", p.name.get_ref().clone())
                .map_err(|e| error(span, ManifestErrorKind::BadName(e.to_string())))?;
            if p.run.get_ref().is_empty() {
                let kind = ManifestErrorKind::EmptyRun(p.name.get_ref().clone());
                return Err(error(Some(p.run.span()), kind));
            }
        }
        for p in &raw.processes {
            for dep in &p.after {
                let name = dep.get_ref();
                let kind = match raw.processes.iter().find(|q| q.name.get_ref() == name) {
                    None => Some(format!("`after` names {name:?}, which is not a process")),
                    Some(q) if q.kind != Kind::Job => Some(format!(
                        "`after` names {name:?}, a service: only jobs finish"
                    )),
                    Some(q) if q.host != p.host => Some(format!(
                        "`after` names {name:?} of host {:?}; {:?} runs on {:?}",
                        q.host,
                        p.name.get_ref(),
                        p.host
                    )),
                    Some(_) => None,
                };
                if let Some(k) = kind {
                    return Err(error(Some(dep.span()), ManifestErrorKind::After(k)));
                }
            }
        }
        if let Some(cycle) = after_cycle(&raw.processes) {
            let kind =
                ManifestErrorKind::After(format!("`after` makes a cycle: {}", cycle.join(" → ")));
            return Err(error(None, kind));
        }
        if let Some(ns) = &raw.bus.namespace {
            Name::new("namespace", ns.get_ref().clone())
                .map_err(|e| error(Some(ns.span()), ManifestErrorKind::BadName(e.to_string())))?;
        }
        Ok(Manifest {
            bus: BusSection {
                namespace: raw.bus.namespace.map(Spanned::into_inner),
                connect: raw.bus.connect,
                listen: raw.bus.listen,
                zenoh_config: raw.bus.zenoh_config,
            },
            processes: raw
                .processes
                .into_iter()
                .map(|p| Process {
                    name: p.name.into_inner(),
                    host: p.host,
                    run: p.run.into_inner(),
                    kind: p.kind,
                    restart: p.restart,
                    max_restarts: p.max_restarts,
                    after: p.after.into_iter().map(Spanned::into_inner).collect(),
                })
                .collect(),
            dir,
        })
    }

    /// Reads and parses the manifest file at `path`; its relative paths start at its folder.
    pub fn read(path: &Path) -> Result<Manifest, ManifestError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| ManifestError {
            file: file.clone(),
            at: None,
            kind: ManifestErrorKind::Io(e.to_string()),
        })?;
        let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        Manifest::parse(&text, &file, dir)
    }

    /// The processes for host `label` (all of them when `None`).
    pub fn for_host<'m>(
        &'m self,
        label: Option<&'m str>,
    ) -> impl Iterator<Item = &'m Process> + 'm {
        self.processes
            .iter()
            .filter(move |p| label.is_none_or(|l| p.host == l))
    }
}

/// A cycle of `after` links, as the names along it (first repeated last), if there is one.
fn after_cycle(procs: &[RawProcess]) -> Option<Vec<String>> {
    let index = |name: &str| procs.iter().position(|p| p.name.get_ref() == name);
    // 0: not seen, 1: on the current path, 2: done.
    fn visit(
        i: usize,
        procs: &[RawProcess],
        index: &dyn Fn(&str) -> Option<usize>,
        mark: &mut [u8],
        path: &mut Vec<usize>,
    ) -> Option<Vec<String>> {
        mark[i] = 1;
        path.push(i);
        for dep in &procs[i].after {
            let Some(j) = index(dep.get_ref()) else {
                continue;
            };
            if mark[j] == 1 {
                let from = path.iter().position(|&k| k == j).unwrap_or(0);
                let mut names: Vec<String> = path[from..]
                    .iter()
                    .map(|&k| procs[k].name.get_ref().clone())
                    .collect();
                names.push(procs[j].name.get_ref().clone());
                return Some(names);
            }
            if mark[j] == 0
                && let Some(c) = visit(j, procs, index, mark, path)
            {
                return Some(c);
            }
        }
        path.pop();
        mark[i] = 2;
        None
    }
    let mut mark = vec![0u8; procs.len()];
    (0..procs.len()).find_map(|i| {
        if mark[i] == 0 {
            visit(i, procs, &index, &mut mark, &mut Vec::new())
        } else {
            None
        }
    })
}

/// 1-based (line, column) of byte `offset` in `text`.
fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    fn parse(text: &str) -> Result<Manifest, ManifestError> {
        Manifest::parse(text, "m.toml", PathBuf::new())
    }

    #[test]
    fn the_example_manifests_parse() {
        let text = include_str!("../../../examples/default.toml");
        let m = Manifest::parse(text, "default", PathBuf::new()).unwrap();
        // The demo runs until Ctrl-C: its learner stays finished, the page stays up.
        assert!(m.processes.iter().all(|p| p.kind == Kind::Service));
        assert!(m.processes.iter().any(|p| p.run[0] == "dash"));
        let text = include_str!("../../../examples/flat.toml");
        let m = Manifest::parse(text, "flat", PathBuf::new()).unwrap();
        assert!(m.processes.iter().any(|p| p.kind == Kind::Job));
        let text = include_str!("../../../examples/hosts/lan.toml");
        let m = Manifest::parse(text, "lan", PathBuf::new()).unwrap();
        let hosts: std::collections::BTreeSet<&str> =
            m.processes.iter().map(|p| p.host.as_str()).collect();
        assert_eq!(hosts.into_iter().collect::<Vec<_>>(), ["A", "B", "C"]);
        let text = include_str!("../../../examples/hosts/sites.toml");
        let m = Manifest::parse(text, "sites", PathBuf::new()).unwrap();
        assert_eq!(
            m.processes.iter().filter(|p| p.run[0] == "router").count(),
            2
        );
    }

    #[test]
    fn errors_name_the_file_line_and_column() {
        let e = parse("[[process]]\nname = \"a\"\nrun = 3\n").unwrap_err();
        assert_eq!((e.file.as_str(), e.at), ("m.toml", Some((3, 7))));
        assert!(matches!(e.kind, ManifestErrorKind::Toml(_)), "{e}");
        assert!(e.to_string().starts_with("m.toml:3:7: "), "{e}");
        let e = parse("[[process]]\nname = \"a\"\nrun = [\"x\"]\nhots = \"b\"\n").unwrap_err();
        assert_eq!(e.at.map(|a| a.0), Some(4));
        assert!(e.to_string().contains("hots"), "{e}");
        let twice =
            "[[process]]\nname = \"a\"\nrun = [\"x\"]\n[[process]]\nname = \"a\"\nrun = [\"y\"]\n";
        let e = parse(twice).unwrap_err();
        assert_eq!(e.kind, ManifestErrorKind::DuplicateName("a".into()));
        assert_eq!(e.at, Some((5, 8)));
        let e = parse("[[process]]\nname = \"a\"\nrun = []\n").unwrap_err();
        assert_eq!(e.kind, ManifestErrorKind::EmptyRun("a".into()));
        assert_eq!(e.at, Some((3, 7)));
        let e = parse("[bus]\nnamespace = \"a/b\"\n").unwrap_err();
        assert!(matches!(e.kind, ManifestErrorKind::BadName(_)), "{e}");
        assert_eq!(e.at, Some((2, 13)));
    }

    #[test]
    fn an_unreadable_file_is_named() {
        let e = Manifest::read(Path::new("/nonexistent/m.toml")).unwrap_err();
        assert_eq!(e.file, "/nonexistent/m.toml");
        assert!(matches!(e.kind, ManifestErrorKind::Io(_)));
    }

    #[test]
    fn after_names_jobs_of_the_same_host_without_cycles() {
        let job = |name: &str, host: &str, after: &str| {
            format!(
                "[[process]]\nname = \"{name}\"\nhost = \"{host}\"\nkind = \"job\"\nrun = [\"x\"]\nafter = [{after}]\n"
            )
        };
        let ok = format!("{}{}", job("a", "h", ""), job("b", "h", "\"a\""));
        let m = parse(&ok).unwrap();
        assert_eq!(m.processes[1].after, ["a"]);
        let e = parse(&format!("{}{}", job("a", "h", ""), job("b", "h", "\"c\""))).unwrap_err();
        assert!(
            e.to_string().contains("\"c\", which is not a process"),
            "{e}"
        );
        assert_eq!(e.at.map(|a| a.0), Some(12));
        let e = parse(&format!("{}{}", job("a", "h", ""), job("b", "g", "\"a\""))).unwrap_err();
        assert!(e.to_string().contains("of host \"h\""), "{e}");
        let service = "[[process]]\nname = \"s\"\nhost = \"h\"\nrun = [\"x\"]\n";
        let e = parse(&format!("{service}{}", job("b", "h", "\"s\""))).unwrap_err();
        assert!(e.to_string().contains("a service"), "{e}");
        let cycle = format!(
            "{}{}{}",
            job("a", "h", "\"c\""),
            job("b", "h", "\"a\""),
            job("c", "h", "\"b\"")
        );
        let e = parse(&cycle).unwrap_err();
        assert!(e.to_string().contains("cycle: a → c → b → a"), "{e}");
    }

    #[test]
    fn host_filter_and_restart_defaults() {
        let text = "[[process]]\nname = \"s\"\nhost = \"robot\"\nrun = [\"sim\"]\n[[process]]\nname = \"j\"\nkind = \"job\"\nrun = [\"agent\"]\n";
        let m = parse(text).unwrap();
        let robot: Vec<_> = m.for_host(Some("robot")).map(|p| p.name.as_str()).collect();
        assert_eq!(robot, ["s"]);
        assert_eq!(m.processes[0].restart_policy(), Restart::Always);
        assert_eq!(m.processes[1].restart_policy(), Restart::OnFailure);
        assert_eq!(m.processes[1].host, "local");
        assert_eq!(m.processes[1].max_restarts, 5);
    }
}
