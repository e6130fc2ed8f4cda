//! skillbus-wire: the wire contract — the data model (every message with its schema name and
//! version), the CBOR codec, the key space and the `Env` trait. No transport: algorithm crates
//! depend on this crate alone, so none of them can reach zenoh or tokio (the tidy test checks
//! their `cargo tree`).

pub mod codec;
pub mod env;
pub mod keys;
pub mod msg;

pub use codec::CodecError;
pub use env::{Env, EnvError};
pub use keys::{KeyError, Keys, LibraryItem, Name};
pub use msg::Message;
