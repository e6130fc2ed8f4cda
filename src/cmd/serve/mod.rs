//! `skillbus serve …`: the bus services of the algorithms (abstraction selection, CST), each
//! until Ctrl-C/SIGTERM.

mod abstraction;
mod cst;

use anyhow::Result;
use clap::Subcommand;

use super::BusArgs;

#[derive(Debug, Subcommand)]
pub enum ServeCommand {
    /// Abstraction selection (seed ch. 4) on `abstraction/select`.
    Abstraction(abstraction::ServeAbstractionArgs),
    /// CST (seed ch. 5) on `cst/segment`; with --stream, also every trajectory published.
    Cst(cst::ServeCstArgs),
}

pub fn run(bus: &BusArgs, cmd: ServeCommand) -> Result<()> {
    match cmd {
        ServeCommand::Abstraction(a) => abstraction::run(bus, a),
        ServeCommand::Cst(a) => cst::run(bus, a),
    }
}
