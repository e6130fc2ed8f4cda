//! The bus benchmark of `skillbus bench bus`: throughput of Transition messages, the
//! `RemoteEnv` round trip, each against raw Zenoh, and vector environment steps against the same
//! environments stepped in process, between this process and a peer process
//! measured in the same run. The peer is a program that takes the `skillbus bench peer` command
//! line and calls [`peer`].

mod harness;
mod peer;
mod round_trip;
mod throughput;
mod vector;

use std::str::FromStr;

pub use harness::Harness;
pub use peer::peer;
pub use round_trip::RoundTrips;
pub use throughput::Throughputs;
pub use vector::VectorRates;

use crate::{BusError, CodecError, EnvError, KeyError};

/// What a bench peer does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PeerKind {
    /// Publish 8-byte raw payloads.
    Raw8,
    /// Publish raw payloads as long as an encoded Transition.
    RawEqual,
    /// Publish typed Transitions.
    Typed,
    /// Serve a raw queryable answering 8 bytes.
    RawQueryable,
    /// Echo every 8-byte put on `{key}/ping` as a put on `{key}/pong`.
    RawEcho,
    /// Connect to the TCP address `key` and echo 8-byte frames: the floor of any transport.
    TcpEcho,
    /// Serve an environment with serve_env.
    Env,
    /// Serve `count` environments as one vector environment with serve_envs.
    VecEnv,
}

impl PeerKind {
    /// Every kind, in the order of [`PeerKind::name`]s.
    pub const ALL: [PeerKind; 8] = [
        PeerKind::Raw8,
        PeerKind::RawEqual,
        PeerKind::Typed,
        PeerKind::RawQueryable,
        PeerKind::RawEcho,
        PeerKind::TcpEcho,
        PeerKind::Env,
        PeerKind::VecEnv,
    ];

    /// The kind's name on the peer's command line (`--kind NAME`).
    pub fn name(self) -> &'static str {
        match self {
            PeerKind::Raw8 => "raw8",
            PeerKind::RawEqual => "raw-equal",
            PeerKind::Typed => "typed",
            PeerKind::RawQueryable => "raw-queryable",
            PeerKind::RawEcho => "raw-echo",
            PeerKind::TcpEcho => "tcp-echo",
            PeerKind::Env => "env",
            PeerKind::VecEnv => "vec-env",
        }
    }
}

impl FromStr for PeerKind {
    type Err = String;

    fn from_str(s: &str) -> Result<PeerKind, String> {
        PeerKind::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| format!("unknown peer kind {s:?}"))
    }
}

/// Why a benchmark failed.
#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    #[error(transparent)]
    Bus(#[from] BusError),
    #[error(transparent)]
    Codec(#[from] CodecError),
    #[error(transparent)]
    Key(#[from] KeyError),
    #[error(transparent)]
    Env(#[from] EnvError),
    #[error("{0}")]
    Zenoh(String),
    #[error("no reply: {0}")]
    NoReply(String),
    #[error("spawning the bench peer")]
    Spawn(#[source] std::io::Error),
    #[error("TCP ping-pong: {0}")]
    Tcp(#[source] std::io::Error),
    #[error("no messages received for {0:?}")]
    NoMessages(PeerKind),
    #[error("bench peer did not appear")]
    NoPeer,
    #[error("no subscriber appeared on {0}")]
    NoSubscriber(String),
}

/// A Zenoh error as a [`BenchError`].
fn zenoh(e: impl std::fmt::Display) -> BenchError {
    BenchError::Zenoh(e.to_string())
}

/// The median of `v` (the upper one of an even count); `v` must not be empty.
fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn peer_kinds_round_trip_through_their_names() {
        for k in PeerKind::ALL {
            assert_eq!(k.name().parse::<PeerKind>(), Ok(k));
        }
        assert!("raw".parse::<PeerKind>().is_err());
    }

    #[test]
    fn the_median_is_the_middle_value() {
        assert_eq!(median(vec![3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(vec![4.0, 1.0, 3.0, 2.0]), 3.0);
        assert!(median(Vec::new()).is_nan());
    }
}
