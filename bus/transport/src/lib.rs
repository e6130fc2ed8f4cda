//! skillbus-bus: the Zenoh transport of the wire contract (`skillbus-wire`, re-exported here):
//! session, typed endpoints, presence, environments over the bus, and the bus benchmark.

pub use skillbus_wire::{codec, keys, msg};

pub mod bench;
pub mod endpoints;
pub mod env;
mod error;
pub mod presence;
pub mod private;
pub mod ps;
pub mod session;

pub use error::BusError;
pub use session::{Bus, BusConfig};
pub use skillbus_wire::{CodecError, Env, EnvError, KeyError, Keys, LibraryItem, Message, Name};
