//! `skillbus dash`: the live dashboard of the namespace (`skillbus_dash`) until Ctrl-C.

use std::net::{IpAddr, SocketAddr};

use anyhow::{Context, Result};
use clap::Args;
use skillbus_dash::{Dash, Limits};

use super::BusArgs;

#[derive(Debug, Args)]
pub struct DashArgs {
    /// Port of the page (0: any free port).
    #[arg(long, default_value_t = 8080)]
    pub port: u16,
    /// Address to listen on (0.0.0.0 to let other hosts open the page).
    #[arg(long, default_value = "127.0.0.1")]
    pub bind: IpAddr,
}

pub fn run(bus_args: &BusArgs, a: DashArgs) -> Result<()> {
    let shutdown = crate::signal::shutdown_channel()?;
    let (bus, presence) = bus_args.open_as("dash")?;
    let dash = Dash::start(&bus, SocketAddr::new(a.bind, a.port), Limits::default())
        .context("starting the dashboard")?;
    let url = format!("http://{}/", dash.addr());
    presence.serves(url.clone());
    println!("dashboard at {url}");
    let _ = shutdown.recv();
    drop(dash);
    drop(presence);
    bus.close()?;
    Ok(())
}
