//! skillbus-library: the skill library store (SQLite persistence, query semantics, bus service).
//!
//! [`Store`] writes (validated, append-only versions, retirements, peers' logs) and [`Reader`]
//! answers queries; both are plain storage code. [`service`] is the only module that touches the
//! bus: it serves a store on `library/**`, listens to `skills/**`, catches up with replicas, and
//! offers a consolidating [`service::LibraryClient`]. [`render`] turns its answers into the text
//! the CLI prints.

pub mod bank;
pub mod bench;
pub mod consolidate;
mod db;
mod error;
pub mod export;
mod index;
pub mod params;
mod read;
pub mod render;
mod rows;
pub mod schema;
pub mod service;
mod store;
pub mod synth;
mod validate;

pub use db::{lock_path, now_ms};
pub use error::LibraryError;
pub use index::{Hit, Hits, Index, IndexChange, IndexEntry};
pub use read::Reader;
pub use store::{Applied, Origin, Retired, Store, Stored};
pub use validate::{Rejection, check_names, validate};
