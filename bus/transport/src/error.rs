//! Errors of the bus transport.

use std::time::Duration;

use crate::{CodecError, KeyError};

/// Why a bus operation failed.
#[derive(Debug, Clone, thiserror::Error)]
pub enum BusError {
    #[error("bad bus configuration: {0}")]
    Config(String),
    #[error("cannot open the Zenoh session: {0}")]
    Open(String),
    #[error("cannot declare {what} on {key}: {reason}")]
    Declare {
        what: &'static str,
        key: String,
        reason: String,
    },
    #[error("cannot publish on {key}: {reason}")]
    Publish { key: String, reason: String },
    #[error("no reply from {key} within {after:?}")]
    Timeout { key: String, after: Duration },
    #[error(
        "nothing answers on {key} (is the process that serves it running, on this namespace and network?)"
    )]
    NoResponder { key: String },
    #[error(
        "{key} says the simulator serves {envs} environments: step them as a vector environment \
         (VecEnv, `sim/{{env}}/batch`) or serve one"
    )]
    Slots { key: String, envs: u32 },
    #[error("{key} answered with an error: {message}")]
    Remote { key: String, message: String },
    #[error("reply from {key}: {source}")]
    Decode { key: String, source: CodecError },
    #[error(transparent)]
    Codec(#[from] CodecError),
    #[error(transparent)]
    Key(#[from] KeyError),
    #[error("cannot start the worker thread {name}: {reason}")]
    Thread { name: String, reason: String },
}

/// A remote environment's transport failure, as the wire `EnvError` carries it.
impl From<BusError> for skillbus_wire::EnvError {
    fn from(e: BusError) -> Self {
        skillbus_wire::EnvError::Transport(Box::new(e))
    }
}
