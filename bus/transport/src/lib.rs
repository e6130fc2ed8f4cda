//! skillbus-bus: the Zenoh transport of the wire contract (`skillbus-wire`, re-exported here):
//! session, typed endpoints, presence, and environments over the bus.

pub use skillbus_wire::{codec, keys, msg};

pub mod endpoints;
pub mod env;
mod error;
pub mod presence;
pub mod session;

pub use error::BusError;
pub use session::{Bus, BusConfig};
pub use skillbus_wire::{CodecError, Env, EnvError, KeyError, Keys, LibraryItem, Message, Name};
