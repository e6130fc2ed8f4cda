//! Abstraction selection on the bus (`skillbus serve abstraction`): the service answering
//! `abstraction/select`, and its clients.

mod client;
mod handler;
mod select;
mod server;
mod sessions;

pub use client::{ClientError, RemoteSession, request, select_once, until_served};
pub use handler::MAX_SESSION_ID;
pub use select::{SelectionFailed, select};
pub use server::{SelectionService, ServiceConfig, ServiceError, ServiceStats};
