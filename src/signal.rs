//! Waiting for Ctrl-C or SIGTERM, the way every long-running subcommand stops.

use std::sync::mpsc;

use anyhow::{Context, Result};

/// A receiver that gets one `()` per SIGINT/SIGTERM/SIGHUP. Call once per process.
pub fn shutdown_channel() -> Result<mpsc::Receiver<()>> {
    let (tx, rx) = mpsc::channel();
    ctrlc::set_handler(move || {
        let _ = tx.send(());
    })
    .context("installing the Ctrl-C/SIGTERM handler")?;
    Ok(rx)
}
