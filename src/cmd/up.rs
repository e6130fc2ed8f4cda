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
    let mut bus = merge_bus(cli_bus, &manifest);
    if bus.host_label.is_none() {
        bus.host_label.clone_from(&a.host);
    }
    let exe = std::env::current_exe().context("locating the skillbus executable")?;
    // `up` holds the host's listening endpoints (the rendezvous every host dials); its children
    // listen on the same addresses with ports of their own, and the peers learn them by gossip.
    let mut children = bus.config()?;
    children.listen = children.listen.iter().map(|e| ephemeral(e)).collect();
    let mut flags = children.to_flags();
    if let Some(label) = &bus.host_label {
        flags.extend(["--host-label".to_owned(), label.clone()]);
    }
    let supervisor = Supervisor::new(exe, flags, procs, manifest.dir.clone());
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

/// `endpoint` with port 0 (`tcp/0.0.0.0:7447` → `tcp/0.0.0.0:0`), its `#…` options kept.
fn ephemeral(endpoint: &str) -> String {
    let (base, options) = endpoint
        .split_once('#')
        .map_or((endpoint, None), |(b, o)| (b, Some(o)));
    let base = match base.rsplit_once(':') {
        Some((host, port)) if port.chars().all(|c| c.is_ascii_digit()) => format!("{host}:0"),
        _ => base.to_owned(),
    };
    match options {
        Some(o) => format!("{base}#{o}"),
        None => base,
    }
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

#[cfg(test)]
mod tests {
    use super::ephemeral;

    #[test]
    fn children_listen_on_ports_of_their_own() {
        assert_eq!(ephemeral("tcp/0.0.0.0:7447"), "tcp/0.0.0.0:0");
        assert_eq!(ephemeral("tcp/[::]:7447"), "tcp/[::]:0");
        assert_eq!(
            ephemeral("tls/10.0.0.2:7448#iface=eth0"),
            "tls/10.0.0.2:0#iface=eth0"
        );
        assert_eq!(
            ephemeral("unixsock-stream/tmp/sock"),
            "unixsock-stream/tmp/sock"
        );
    }
}
