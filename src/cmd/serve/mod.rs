//! `skillbus serve …`: the bus services of the algorithms, each until Ctrl-C/SIGTERM.

mod cst;

use anyhow::Result;
use clap::Subcommand;

use super::BusArgs;

#[derive(Debug, Subcommand)]
pub enum ServeCommand {
    /// CST (seed ch. 5) on `cst/segment`; with --stream, also every trajectory published.
    Cst(cst::ServeCstArgs),
}

pub fn run(bus: &BusArgs, cmd: ServeCommand) -> Result<()> {
    match cmd {
        ServeCommand::Cst(a) => cst::run(bus, a),
    }
}
