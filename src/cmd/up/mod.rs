//! `skillbus up`: start a manifest's processes as children, prefix their logs, restart crashed
//! ones with backoff, and stop them all in reverse order on Ctrl-C/SIGTERM.

mod manifest;
mod supervisor;

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Result, bail};
use clap::Args;

pub use manifest::{Manifest, Process};

use super::BusArgs;

#[derive(Debug, Args)]
pub struct UpArgs {
    /// Manifest (TOML). Without one, the built-in demo (examples/default.toml) runs.
    pub manifest: Option<PathBuf>,
    /// Start only the processes of this host label.
    #[arg(long)]
    pub host: Option<String>,
}

pub fn run(cli_bus: &BusArgs, a: UpArgs) -> Result<ExitCode> {
    let manifest = Manifest::load(a.manifest.as_deref())?;
    let procs: Vec<Process> = manifest.for_host(a.host.as_deref()).cloned().collect();
    if procs.is_empty() {
        let mut hosts: Vec<&str> = manifest.processes.iter().map(|p| p.host.as_str()).collect();
        hosts.dedup();
        bail!(
            "the manifest has no processes for host {:?} (hosts: {})",
            a.host.unwrap_or_default(),
            hosts.join(", ")
        );
    }
    let bus = merge_bus(cli_bus, &manifest);
    supervisor::Supervisor::new(bus, procs, manifest.dir.clone()).run()
}

/// Command-line bus flags win over the manifest's `[bus]` section.
fn merge_bus(cli: &BusArgs, m: &Manifest) -> BusArgs {
    let mut b = cli.clone();
    if let (Some(ns), "default") = (&m.bus.namespace, cli.namespace.as_str()) {
        b.namespace = ns.clone();
    }
    if b.connect.is_empty() {
        b.connect = m.bus.connect.clone();
    }
    if b.listen.is_empty() {
        b.listen = m.bus.listen.clone();
    }
    if b.zenoh_config.is_none() {
        b.zenoh_config = m.bus.zenoh_config.as_ref().map(|p| m.dir.join(p));
    }
    b.instance = None;
    b
}
