//! The launch manifest (TOML): the bus and the processes to start, each with a host label.

use std::collections::HashSet;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use serde::Deserialize;

/// The manifest used when `skillbus up` is given none.
pub const DEFAULT_MANIFEST: &str = include_str!("../../../examples/default.toml");

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    #[serde(default)]
    pub bus: BusSection,
    #[serde(default, rename = "process")]
    pub processes: Vec<Process>,
    /// Directory relative paths in the manifest are resolved against.
    #[serde(skip)]
    pub dir: PathBuf,
}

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

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Process {
    /// Unique name: the log prefix and the instance name the process announces.
    pub name: String,
    /// Host label; `skillbus up --host LABEL` starts only that host's processes.
    #[serde(default = "default_host")]
    pub host: String,
    /// The `skillbus` subcommand and its arguments.
    pub run: Vec<String>,
    #[serde(default)]
    pub kind: Kind,
    /// Default: `always` for services, `on-failure` for jobs.
    pub restart: Option<Restart>,
    /// Give up after this many quick consecutive restarts (a run shorter than 30 s).
    #[serde(default = "default_max_restarts")]
    pub max_restarts: u32,
}

fn default_host() -> String {
    "local".to_owned()
}

fn default_max_restarts() -> u32 {
    5
}

impl Process {
    pub fn restart_policy(&self) -> Restart {
        self.restart.unwrap_or(match self.kind {
            Kind::Service => Restart::Always,
            Kind::Job => Restart::OnFailure,
        })
    }
}

impl Manifest {
    /// Parses a manifest; `origin` names it in errors (file path or "built-in default").
    pub fn parse(text: &str, origin: &str, dir: PathBuf) -> Result<Manifest> {
        let mut m: Manifest = toml::from_str(text).map_err(|e| anyhow::anyhow!("{origin}: {e}"))?;
        m.dir = dir;
        let mut names = HashSet::new();
        for p in &m.processes {
            if !names.insert(p.name.as_str()) {
                bail!("{origin}: process name {:?} is used twice", p.name);
            }
            skillbus_bus::Name::new("process", p.name.clone())
                .map_err(|e| anyhow::anyhow!("{origin}: {e}"))?;
            if p.run.is_empty() {
                bail!("{origin}: process {:?} has an empty `run`", p.name);
            }
        }
        if let Some(ns) = &m.bus.namespace {
            skillbus_bus::Name::new("namespace", ns.clone())
                .map_err(|e| anyhow::anyhow!("{origin}: {e}"))?;
        }
        Ok(m)
    }

    /// Loads a manifest file, or the built-in default when `path` is `None`.
    pub fn load(path: Option<&Path>) -> Result<Manifest> {
        match path {
            None => Manifest::parse(
                DEFAULT_MANIFEST,
                "built-in default manifest",
                std::env::current_dir()?,
            ),
            Some(path) => {
                let text = std::fs::read_to_string(path)
                    .with_context(|| format!("reading {}", path.display()))?;
                let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
                Manifest::parse(&text, &path.display().to_string(), dir)
            }
        }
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_manifest_parses() {
        let m = Manifest::load(None).unwrap();
        assert!(m.processes.iter().any(|p| p.kind == Kind::Job));
    }

    #[test]
    fn errors_name_the_file_and_line() {
        let err = Manifest::parse(
            "[[process]]\nname = \"a\"\nrun = 3\n",
            "m.toml",
            PathBuf::new(),
        )
        .unwrap_err();
        let msg = format!("{err:#}");
        assert!(msg.contains("m.toml") && msg.contains("line 3"), "{msg}");
        let err = Manifest::parse(
            "[[process]]\nname = \"a\"\nrun = [\"x\"]\nhots = \"b\"\n",
            "m.toml",
            PathBuf::new(),
        )
        .unwrap_err();
        assert!(format!("{err:#}").contains("hots"), "{err:#}");
        let twice =
            "[[process]]\nname = \"a\"\nrun = [\"x\"]\n[[process]]\nname = \"a\"\nrun = [\"y\"]\n";
        assert!(
            format!(
                "{:#}",
                Manifest::parse(twice, "m.toml", PathBuf::new()).unwrap_err()
            )
            .contains("twice")
        );
    }

    #[test]
    fn host_filter_and_restart_defaults() {
        let text = "[[process]]\nname = \"s\"\nhost = \"robot\"\nrun = [\"sim\"]\n[[process]]\nname = \"j\"\nkind = \"job\"\nrun = [\"agent\"]\n";
        let m = Manifest::parse(text, "m", PathBuf::new()).unwrap();
        let robot: Vec<_> = m.for_host(Some("robot")).map(|p| p.name.as_str()).collect();
        assert_eq!(robot, ["s"]);
        assert_eq!(m.processes[0].restart_policy(), Restart::Always);
        assert_eq!(m.processes[1].restart_policy(), Restart::OnFailure);
    }
}
