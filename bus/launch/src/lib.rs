//! skillbus-launch: what `skillbus up` does without the bus. A launch [`Manifest`] (TOML: the
//! bus section and the processes, each with a host label) with typed errors naming the file,
//! line and column, and the [`Supervisor`] that starts the processes as children, prefixes
//! their output, restarts crashed ones with backoff and stops them all in reverse order.
//!
//! The bus session `up` holds and the flags its children join with are the caller's: this
//! crate spawns programs and reads files, and never touches the transport.

mod error;
mod manifest;
mod supervisor;

pub use error::{ManifestError, ManifestErrorKind, SupervisorError};
pub use manifest::{BusSection, Kind, Manifest, Process, Restart};
pub use supervisor::{Outcome, Supervisor};
