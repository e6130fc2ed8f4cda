//! The benchmark's side of the bus: a private session on an ephemeral loopback port, and the
//! peer processes it spawns connected to it.

use std::path::PathBuf;
use std::process::{Child, Command, Stdio};

use super::{BenchError, PeerKind};
use crate::session::WELL_KNOWN_ENDPOINT;
use crate::{Bus, BusConfig, Name};

/// The parent's private bus and how to start peers on it.
#[derive(Debug)]
pub struct Harness {
    pub(super) bus: Bus,
    pub(super) ns: String,
    locator: String,
    program: PathBuf,
}

impl Harness {
    /// Opens a session on namespace `bench-PID`; peers are `program` (which must take the
    /// `skillbus` command line: bus flags, then `bench peer --kind K --key KEY --count N`).
    pub fn open(program: PathBuf) -> Result<Harness, BenchError> {
        let ns = format!("bench-{}", std::process::id());
        let bus = Bus::open(&BusConfig {
            namespace: Name::new("namespace", ns.clone())?,
            connect: vec![],
            listen: vec!["tcp/127.0.0.1:0".to_owned()],
            config_file: None,
            well_known: WELL_KNOWN_ENDPOINT.to_owned(),
        })?;
        let locator = bus
            .locators()
            .into_iter()
            .next()
            .ok_or(BenchError::NoLocator)?;
        Ok(Harness {
            bus,
            ns,
            locator,
            program,
        })
    }

    /// The key of the measurement of `kind`.
    pub(super) fn key(&self, kind: PeerKind) -> String {
        format!("skillbus/{}/bench/{kind:?}", self.ns)
    }

    pub(super) fn spawn(&self, kind: PeerKind, key: &str, count: u64) -> Result<Child, BenchError> {
        Command::new(&self.program)
            .args([
                "--namespace",
                &self.ns,
                "--connect",
                &self.locator,
                "--listen",
                "tcp/127.0.0.1:0",
            ])
            .args(["bench", "peer", "--kind", kind.name()])
            .args(["--key", key, "--count", &count.to_string()])
            .stdin(Stdio::piped())
            .spawn()
            .map_err(BenchError::Spawn)
    }
}
