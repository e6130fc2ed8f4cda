//! `skillbus serve …`: the bus services of the algorithms (abstraction selection; CST later),
//! each until Ctrl-C/SIGTERM.

mod abstraction;

use anyhow::Result;
use clap::Subcommand;

use super::BusArgs;

#[derive(Debug, Subcommand)]
pub enum ServeCommand {
    /// Abstraction selection (seed ch. 4) on `abstraction/select`.
    Abstraction(abstraction::ServeAbstractionArgs),
}

pub fn run(bus: &BusArgs, cmd: ServeCommand) -> Result<()> {
    match cmd {
        ServeCommand::Abstraction(a) => abstraction::run(bus, a),
    }
}
