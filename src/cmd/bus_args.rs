//! The bus options every subcommand shares, and opening a session with presence from them.

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Args;
use skillbus_bus::presence::Presence;
use skillbus_bus::{Bus, BusConfig, Name};

/// How to join the bus. With none of these, processes on one machine find each other through
/// the well-known loopback port 7447 (see README: "Several hosts").
#[derive(Debug, Clone, Args)]
pub struct BusArgs {
    /// Namespace separating experiments that share a network.
    #[arg(
        long,
        global = true,
        env = "SKILLBUS_NAMESPACE",
        default_value = "default"
    )]
    pub namespace: String,
    /// Zenoh endpoint to connect to (repeatable), e.g. tcp/10.0.0.2:7447. Replaces the default.
    #[arg(long, global = true, value_name = "ENDPOINT")]
    pub connect: Vec<String>,
    /// Zenoh endpoint to listen on (repeatable), e.g. tcp/0.0.0.0:7447. Replaces the default.
    #[arg(long, global = true, value_name = "ENDPOINT")]
    pub listen: Vec<String>,
    /// JSON5 Zenoh configuration file (TLS, authentication, access control, router mode).
    #[arg(long, global = true, env = "ZENOH_CONFIG", value_name = "FILE")]
    pub zenoh_config: Option<PathBuf>,
    /// Rendezvous endpoint of the zero-configuration default.
    #[arg(long, global = true, env = "SKILLBUS_WELL_KNOWN", default_value = skillbus_bus::session::WELL_KNOWN_ENDPOINT, hide = true)]
    pub well_known: String,
    /// Instance name this process announces (default: HOST-PID).
    #[arg(long, global = true, env = "SKILLBUS_INSTANCE")]
    pub instance: Option<String>,
}

impl BusArgs {
    /// The bus configuration these options describe.
    pub fn config(&self) -> Result<BusConfig> {
        Ok(BusConfig {
            namespace: Name::new("namespace", self.namespace.clone())?,
            connect: self.connect.clone(),
            listen: self.listen.clone(),
            config_file: self.zenoh_config.clone(),
            well_known: self.well_known.clone(),
        })
    }

    /// The equivalent command-line flags, for child processes.
    pub fn to_flags(&self) -> Vec<String> {
        let mut flags = vec!["--namespace".to_owned(), self.namespace.clone()];
        if self.well_known != skillbus_bus::session::WELL_KNOWN_ENDPOINT {
            flags.extend(["--well-known".to_owned(), self.well_known.clone()]);
        }
        for c in &self.connect {
            flags.extend(["--connect".to_owned(), c.clone()]);
        }
        for l in &self.listen {
            flags.extend(["--listen".to_owned(), l.clone()]);
        }
        if let Some(f) = &self.zenoh_config {
            flags.extend(["--zenoh-config".to_owned(), f.display().to_string()]);
        }
        flags
    }

    /// Opens the bus.
    pub fn open(&self) -> Result<Bus> {
        let config = self.config()?;
        Bus::open(&config)
            .with_context(|| format!("joining the bus (namespace {})", self.namespace))
    }

    /// Opens the bus and announces this process as `role`.
    pub fn open_as(&self, role: &str) -> Result<(Bus, Presence)> {
        let bus = self.open()?;
        let host = hostname();
        let instance = match &self.instance {
            Some(i) => i.clone(),
            None => format!("{host}-{}", std::process::id()),
        };
        let role = Name::new("role", role)?;
        let instance = Name::new(
            "instance",
            instance.replace(['/', '*', '$', '?', '#', ' '], "_"),
        )?;
        let presence = bus
            .announce(&role, &instance, &host)
            .context("announcing presence")?;
        tracing::info!(zid = %bus.zid(), locators = ?bus.locators(), "joined the bus as {role}/{instance}");
        Ok((bus, presence))
    }
}

/// This machine's host name.
pub fn hostname() -> String {
    hostname::get()
        .map(|h| h.to_string_lossy().into_owned())
        .unwrap_or_else(|_| "localhost".to_owned())
}
