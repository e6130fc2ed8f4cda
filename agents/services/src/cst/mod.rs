//! CST on the bus (`skillbus serve cst`): the service answering `cst/segment` with a skill
//! tree, its streaming mode (segment every trajectory published under `trajectories/**`, merge
//! it into one tree per environment, publish the tree's skills on `skills/{id}`), and a client.

mod handler;
mod server;
mod stream;

pub use handler::{Handler, SegmentSetup, unix_ms};
pub use server::{CstService, ServiceConfig, ServiceError, ServiceStats};
pub use stream::{StreamConfig, StreamStats, Streamer};

use std::time::Duration;

use skillbus_bus::msg::{SegmentReply, SegmentRequest};
use skillbus_bus::{Bus, BusError};

/// Asks the `cst/segment` service on `bus` and waits up to `timeout` for its reply.
///
/// # Errors
/// No service, a timeout, or the service's refusal ([`BusError::Remote`] with its reason).
pub fn segment(
    bus: &Bus,
    request: &SegmentRequest,
    timeout: Duration,
) -> Result<SegmentReply, BusError> {
    bus.query(&bus.keys().cst_segment(), request, timeout)
}
