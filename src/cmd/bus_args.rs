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
    /// Zenoh mode: `peer` (default) or `client` (everything through the routers it connects
    /// to; see `skillbus router`).
    #[arg(long, global = true, value_parser = ["peer", "client"])]
    pub mode: Option<String>,
    /// Host label this process announces (default: the machine's host name); `skillbus up
    /// --host LABEL` gives its processes the manifest's label.
    #[arg(long, global = true, env = "SKILLBUS_HOST", value_name = "LABEL")]
    pub host_label: Option<String>,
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
            mode: self.mode.clone(),
        })
    }

    /// Opens the bus.
    pub fn open(&self) -> Result<Bus> {
        let config = self.config()?;
        Bus::open(&config)
            .with_context(|| format!("joining the bus (namespace {})", self.namespace))
    }

    /// Opens the bus and announces this process as `role` (instance: `--instance`, or HOST-PID).
    pub fn open_as(&self, role: &str) -> Result<(Bus, Presence)> {
        let bus = self.open()?;
        let presence = bus
            .announce_on(role, self.instance.as_deref(), self.host_label.as_deref())
            .context("announcing presence")?;
        Ok((bus, presence))
    }
}
