//! `skillbus serve abstraction`: the abstraction-selection service, announced as role
//! `abstraction`, until Ctrl-C/SIGTERM.

use std::time::Duration;

use anyhow::{Context, Result};
use clap::Args;
use skillbus_services::abstraction::{SelectionService, ServiceConfig};

use crate::cmd::BusArgs;

#[derive(Debug, Args)]
pub struct ServeAbstractionArgs {
    /// The name the service announces (`alive/abstraction/NAME`) and answers as (default:
    /// HOST-PID, or --instance).
    #[arg(long)]
    pub name: Option<String>,
    /// Seconds after which an unused session is dropped.
    #[arg(long, default_value_t = 600.0)]
    pub session_timeout: f64,
    /// Most sessions open at once.
    #[arg(long, default_value_t = 64)]
    pub max_sessions: usize,
    /// Seconds before a `sim/{env}/spec` query for an env library is given up.
    #[arg(long, default_value_t = 3.0)]
    pub spec_timeout: f64,
}

fn seconds(what: &str, s: f64) -> Result<Duration> {
    Duration::try_from_secs_f64(s).with_context(|| format!("--{what} {s} is not a duration"))
}

pub fn run(bus_args: &BusArgs, a: ServeAbstractionArgs) -> Result<()> {
    let shutdown = crate::signal::shutdown_channel()?;
    let mut bus_args = bus_args.clone();
    if let Some(name) = &a.name {
        bus_args.instance = Some(name.clone());
    }
    let (bus, presence) = bus_args.open_as("abstraction")?;
    presence.serves("abstraction/select");
    let instance = presence.instance().to_owned();
    let mut config = ServiceConfig::new(instance);
    config.idle_timeout = seconds("session-timeout", a.session_timeout)?;
    config.max_sessions = a.max_sessions;
    config.spec_timeout = seconds("spec-timeout", a.spec_timeout)?;
    let service =
        SelectionService::start(&bus, config).context("starting abstraction selection")?;
    tracing::info!(
        "abstraction selection serving as {} on {}",
        service.name(),
        bus.keys().abstraction_select()
    );
    let _ = shutdown.recv();
    let st = service.stats();
    tracing::info!(
        requests = st.requests,
        answered = st.answered,
        refused = st.refused,
        undecodable = st.undecodable,
        sessions_opened = st.sessions_opened,
        sessions_expired = st.sessions_expired,
        "abstraction selection shutting down"
    );
    service.shutdown();
    drop(presence);
    bus.close()?;
    Ok(())
}
