//! The benchmark's side of the bus: a private session on an ephemeral loopback port, and the
//! peer processes it spawns connected to it.

use std::path::PathBuf;
use std::process::{Child, Command, Stdio};

use super::{BenchError, PeerKind};
use crate::private::PrivateBus;

/// The parent's private bus and how to start peers on it.
#[derive(Debug)]
pub struct Harness {
    pub(super) private: PrivateBus,
    program: PathBuf,
}

impl Harness {
    /// Opens a session on namespace `bench-PID`; peers are `program` (which must take the
    /// `skillbus` command line: bus flags, then `bench peer --kind K --key KEY --count N`).
    /// With `config_file`, this process and the peers use that Zenoh configuration (to measure
    /// transport settings such as `transport.unicast.lowlatency`).
    pub fn open(program: PathBuf, config_file: Option<PathBuf>) -> Result<Harness, BenchError> {
        let private = PrivateBus::open_with(&format!("bench-{}", std::process::id()), config_file)?;
        Ok(Harness { private, program })
    }

    /// The key of the measurement of `kind`.
    pub(super) fn key(&self, kind: PeerKind) -> String {
        format!("skillbus/{}/bench/{kind:?}", self.private.namespace)
    }

    pub(super) fn spawn(&self, kind: PeerKind, key: &str, count: u64) -> Result<Child, BenchError> {
        Command::new(&self.program)
            .args(self.private.child_flags())
            .args(["bench", "peer", "--kind", kind.name()])
            .args(["--key", key, "--count", &count.to_string()])
            .stdin(Stdio::piped())
            .spawn()
            .map_err(BenchError::Spawn)
    }
}
