//! `skillbus agent playroom`: the flags of the Continuous Playroom agent (seed §4.2.1–4.2.2)
//! against a remote Playroom (`skillbus_services::agent::PlayroomRun`), a line per episode.

use std::time::Duration;

use anyhow::Result;
use clap::{Args, ValueEnum};
use skillbus_services::agent::{PLAYROOM_HEADER, PlayroomRun, SelectionWhere};

use super::BusArgs;
use super::agent::RemoteArgs;
use super::playroom_args::{OptionsArg, PlayroomArgs};

/// Where selection options run their abstraction selection.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SelectionWhereArg {
    /// In this process.
    Local,
    /// In the abstraction-selection service on the bus (`skillbus serve abstraction`), one
    /// session per option; the library is the one in the environment's spec.
    Remote,
}

#[derive(Debug, Args)]
pub struct PlayroomAgentArgs {
    #[command(flatten)]
    pub remote: RemoteArgs,
    /// How options learn their policies.
    #[arg(long, value_enum, default_value = "select")]
    pub options: OptionsArg,
    /// Where abstraction selection runs (for `--options select`).
    #[arg(long, value_enum, default_value = "local")]
    pub selection: SelectionWhereArg,
    #[arg(long, default_value_t = 30)]
    pub episodes: u64,
    #[command(flatten)]
    pub playroom: PlayroomArgs,
    /// Seconds a remote selection request may take (`--selection remote`).
    #[arg(long, default_value_t = 30.0)]
    pub select_timeout: f64,
    /// Seed of the agent; episode k resets the environment with seed + k.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Name under which episode statistics are published (metrics/{agent}/episodes).
    #[arg(long, default_value = "playroom")]
    pub agent: String,
}

pub fn playroom(bus_args: &BusArgs, a: PlayroomAgentArgs) -> Result<()> {
    let (bus, _presence) = bus_args.open_as("agent")?;
    let run = PlayroomRun {
        remote: a.remote.remote(),
        kind: a.options.into(),
        config: a.playroom.config(),
        selection: match a.selection {
            SelectionWhereArg::Local => SelectionWhere::Local,
            SelectionWhereArg::Remote => SelectionWhere::Remote,
        },
        select_timeout: Duration::from_secs_f64(a.select_timeout),
        episodes: a.episodes,
        seed: a.seed,
        agent: a.agent,
    };
    println!("{PLAYROOM_HEADER}");
    run.run(&bus, |d| {
        for line in PlayroomRun::lines(d) {
            println!("{line}");
        }
    })?;
    Ok(())
}
