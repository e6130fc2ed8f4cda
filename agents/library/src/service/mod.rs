//! The library on the bus: the store process's endpoints, its writer, replica catch-up, and the
//! client every other process uses. The only module of this crate that touches the bus.

mod catchup;
mod client;
mod counters;
mod endpoints;
mod queries;
mod server;
mod transfer;
mod writer;

pub use catchup::CatchUp;
pub use client::{ClientError, LibraryClient};
pub use server::{LibraryService, ServiceConfig, ServiceError};
pub use transfer::{Exported, Imported, TransferError};
