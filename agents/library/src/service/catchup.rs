//! Replica catch-up: find the other stores (`library/stats`), learn the environments they know,
//! and read each one's log from where this store left off (`library/log/{store}?after=N`),
//! handing every page to the writer, which applies it and advances the cursor in one
//! transaction.

use std::sync::mpsc;
use std::time::Duration;

use skillbus_bus::msg::{EnvList, LibraryStats, LogPage};
use skillbus_bus::{Bus, LibraryItem, Name};

use super::writer::Job;
use crate::Reader;
use crate::params::selector;

/// Log entries per catch-up query.
const PAGE: usize = 200;

/// What one round of catch-up did.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct CatchUp {
    pub peers: usize,
    pub versions: u64,
    pub retirements: u64,
    pub duplicates: u64,
    pub rejected: u64,
}

/// One round of catch-up with every peer store that answers within `timeout`.
pub fn run(
    bus: &Bus,
    reader: &Reader,
    jobs: &mpsc::Sender<Job>,
    timeout: Duration,
) -> Result<CatchUp, String> {
    let keys = bus.keys();
    let me = reader.store_id().to_owned();
    let peers: Vec<String> = bus
        .gather::<String, LibraryStats>(&keys.library_stats(), None, timeout)
        .map_err(|e| e.to_string())?
        .into_iter()
        .filter_map(|r| r.result.ok())
        .map(|s| s.store)
        .filter(|s| *s != me)
        .collect();
    let mut report = CatchUp {
        peers: peers.len(),
        ..CatchUp::default()
    };
    if peers.is_empty() {
        return Ok(report);
    }
    let envs: Vec<_> = bus
        .gather::<String, EnvList>(&keys.library_envs(), None, timeout)
        .map_err(|e| e.to_string())?
        .into_iter()
        .filter_map(|r| r.result.ok())
        .flat_map(|l| l.envs)
        .collect();
    let (done_tx, done_rx) = mpsc::channel();
    jobs.send(Job::LearnEnvs {
        envs,
        done: done_tx,
    })
    .map_err(|_| "the writer stopped".to_owned())?;
    done_rx
        .recv()
        .map_err(|_| "the writer stopped".to_owned())?;

    for peer in peers {
        let name = Name::new("store", peer.as_str()).map_err(|e| e.to_string())?;
        let key = keys.library_item(LibraryItem::Log, &name);
        let before = report.clone();
        loop {
            let after = reader.peer_cursor(&peer).map_err(|e| e.to_string())?;
            let sel = selector(
                &key,
                &[("after", after.to_string()), ("limit", PAGE.to_string())],
            );
            let page: LogPage = match bus.get(&sel, timeout) {
                Ok(p) => p,
                Err(e) => {
                    tracing::warn!("catch-up with store {peer} stopped: {e}");
                    break;
                }
            };
            let more = page.more;
            if page.entries.is_empty() {
                break;
            }
            let (tx, rx) = mpsc::channel();
            jobs.send(Job::Apply { page, done: tx })
                .map_err(|_| "the writer stopped".to_owned())?;
            let applied = rx.recv().map_err(|_| "the writer stopped".to_owned())??;
            report.versions += applied.versions;
            report.retirements += applied.retirements;
            report.duplicates += applied.duplicates;
            report.rejected += applied.rejected.len() as u64;
            if !more {
                break;
            }
        }
        if report != before {
            tracing::info!(
                "caught up with store {peer}: {} new versions, {} retirements, {} already here, {} refused",
                report.versions - before.versions,
                report.retirements - before.retirements,
                report.duplicates - before.duplicates,
                report.rejected - before.rejected,
            );
        }
    }
    Ok(report)
}
