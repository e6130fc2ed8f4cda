//! Cross-process system tests: real `skillbus` processes, real Zenoh sessions on loopback.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod bad_messages;
mod chaining;
mod cst;
mod learners;
mod library;
mod mesh;
mod presence;
mod remote_env;
mod support;
mod up;
