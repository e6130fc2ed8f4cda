//! Cross-process system tests: real `skillbus` processes, real Zenoh sessions on loopback.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod abstraction;
mod bad_messages;
mod chaining;
mod cst;
mod dash;
mod demo;
mod faults;
mod full_disk;
mod hosts;
mod learners;
mod library;
mod mesh;
mod presence;
mod record;
mod redroom;
mod redroom_transfer;
mod remote_env;
mod router;
mod secure;
mod support;
mod up;
