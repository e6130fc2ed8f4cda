//! `skillbus router`: a Zenoh router (the zenoh crate's own, mode `router`) that sites and
//! client-mode processes connect through, until Ctrl-C/SIGTERM.

use anyhow::{Context, Result};
use clap::Args;

use super::BusArgs;

/// Listens on `--listen` (default `tcp/0.0.0.0:7447`) and connects to the routers of other
/// sites given by `--connect`.
#[derive(Debug, Args)]
pub struct RouterArgs {}

pub fn run(bus_args: &BusArgs, _: RouterArgs) -> Result<()> {
    let shutdown = crate::signal::shutdown_channel()?;
    let mut bus_args = bus_args.clone();
    bus_args.mode = None;
    if bus_args.listen.is_empty() {
        bus_args.listen = vec!["tcp/0.0.0.0:7447".to_owned()];
    }
    let mut config = bus_args.config()?;
    config.mode = Some("router".to_owned());
    let bus = skillbus_bus::Bus::open(&config).context("starting the router")?;
    let presence = bus
        .announce_as("router", bus_args.instance.as_deref())
        .context("announcing presence")?;
    let locators = bus.locators();
    presence.serves(format!("router {}", locators.join(" ")));
    println!("router listening on {}", locators.join(", "));
    let _ = shutdown.recv();
    drop(presence);
    bus.close()?;
    Ok(())
}
