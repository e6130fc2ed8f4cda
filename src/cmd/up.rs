//! `skillbus up`: start a manifest's processes as children, prefix their logs, restart crashed
//! ones with backoff, and stop them all in reverse order on Ctrl-C/SIGTERM.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result, bail};
use clap::Args;
use skillbus_launch::{Manifest, Outcome, Process, Supervisor};

use super::BusArgs;

/// The manifest used when `skillbus up` is given none.
const DEFAULT_MANIFEST: &str = include_str!("../../examples/default.toml");

#[derive(Debug, Args)]
pub struct UpArgs {
    /// Manifest (TOML). Without one, the built-in demo (examples/default.toml) runs.
    pub manifest: Option<PathBuf>,
    /// Start only the processes of this host label.
    #[arg(long)]
    pub host: Option<String>,
}

pub fn run(cli_bus: &BusArgs, a: UpArgs) -> Result<ExitCode> {
    let manifest = match &a.manifest {
        None => Manifest::parse(
            DEFAULT_MANIFEST,
            "built-in default manifest",
            std::env::current_dir()?,
        )?,
        Some(path) => Manifest::read(path)?,
    };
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
    let exe = std::env::current_exe().context("locating the skillbus executable")?;
    let supervisor = Supervisor::new(exe, bus.config()?.to_flags(), procs, manifest.dir.clone());
    let shutdown = crate::signal::shutdown_channel()?;
    // `up` holds a session of its own: on a fresh machine it takes the well-known port, so
    // the children mesh through it and stay meshed when any of them restarts.
    let (session, _presence) = bus.open_as("up")?;
    let outcome = supervisor.run(shutdown)?;
    drop(session);
    Ok(match outcome {
        Outcome::Success => ExitCode::SUCCESS,
        Outcome::Failure => ExitCode::FAILURE,
    })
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
