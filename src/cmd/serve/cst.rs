//! `skillbus serve cst`: the CST service on `cst/segment`, announced as role `cst`; with
//! `--stream` it also segments every trajectory published under `trajectories/**`, merges it
//! into its env's skill tree and publishes the tree's skills on `skills/{id}`.

use std::path::PathBuf;
use std::time::Duration;

use anyhow::{Context, Result};
use clap::Args;
use skillbus_services::cst::{CstService, ServiceConfig, StreamConfig, Streamer};

use crate::cmd::BusArgs;
use skillbus_experiments::files::{read_abstractions, read_segment_params};

#[derive(Debug, Args)]
pub struct ServeCstArgs {
    /// The name the service announces (`alive/cst/NAME`) and answers as (default: HOST-PID,
    /// or --instance); streamed skills are `NAME-ENV-nK`.
    #[arg(long)]
    pub name: Option<String>,
    /// Also segment every trajectory published under `trajectories/**` and publish the skills.
    #[arg(long)]
    pub stream: bool,
    /// Streaming: the abstraction library (JSON list of Abstractions) for every env; default:
    /// each env's spec (`sim/{env}/spec`).
    #[arg(long)]
    pub library: Option<PathBuf>,
    /// Streaming: segmenter/merge parameters (JSON SegmentParams; default: the seed's Pinball
    /// values).
    #[arg(long)]
    pub params: Option<PathBuf>,
    /// Seconds before a `sim/{env}/spec` query is given up.
    #[arg(long, default_value_t = 3.0)]
    pub spec_timeout: f64,
}

pub fn run(bus_args: &BusArgs, a: ServeCstArgs) -> Result<()> {
    let shutdown = crate::signal::shutdown_channel()?;
    let spec_timeout = Duration::try_from_secs_f64(a.spec_timeout)
        .with_context(|| format!("--spec-timeout {} is not a duration", a.spec_timeout))?;
    let library = a.library.as_deref().map(read_abstractions).transpose()?;
    let params = read_segment_params(a.params.as_deref())?;
    let mut bus_args = bus_args.clone();
    if let Some(name) = &a.name {
        bus_args.instance = Some(name.clone());
    }
    let (bus, presence) = bus_args.open_as("cst")?;
    let instance = presence.instance().to_owned();
    presence.serves("cst/segment");
    if a.stream {
        presence.serves("trajectories/** → skills");
    }
    let mut config = ServiceConfig::new(instance.clone());
    config.spec_timeout = spec_timeout;
    let service = CstService::start(&bus, config).context("starting the CST service")?;
    let streamer = if a.stream {
        Some(
            Streamer::start(
                &bus,
                StreamConfig {
                    name: instance,
                    library,
                    params,
                    spec_timeout,
                },
            )
            .context("starting the CST stream")?,
        )
    } else {
        None
    };
    tracing::info!(
        "CST serving as {} on {}{}",
        service.name(),
        bus.keys().cst_segment(),
        if a.stream {
            " and streaming trajectories/**"
        } else {
            ""
        }
    );
    let _ = shutdown.recv();
    let st = service.stats();
    tracing::info!(
        requests = st.requests,
        answered = st.answered,
        refused = st.refused,
        undecodable = st.undecodable,
        "CST service shutting down"
    );
    if let Some(s) = streamer {
        let st = s.stats();
        tracing::info!(
            received = st.received,
            merged = st.merged,
            refused = st.refused,
            undecodable = st.undecodable,
            published = st.published,
            "CST stream shutting down"
        );
        s.shutdown();
    }
    service.shutdown();
    drop(presence);
    bus.close()?;
    Ok(())
}
