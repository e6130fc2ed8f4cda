//! skillbus-bus: the wire contract (data model, codec, key space) and, with the `transport`
//! feature, the Zenoh transport (session, typed endpoints, presence, remote environments).

pub mod codec;
pub mod env;
pub mod keys;
pub mod msg;

#[cfg(feature = "transport")]
pub mod endpoints;
#[cfg(feature = "transport")]
mod error;
#[cfg(feature = "transport")]
pub mod presence;
#[cfg(feature = "transport")]
pub mod session;

pub use codec::CodecError;
pub use env::{Env, EnvError};
pub use keys::{KeyError, Keys, LibraryItem, Name};
pub use msg::Message;

#[cfg(feature = "transport")]
pub use error::BusError;
#[cfg(feature = "transport")]
pub use session::{Bus, BusConfig};
