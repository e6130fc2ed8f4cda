//! Cross-process system tests: real `skillbus` processes, real Zenoh sessions on loopback.

mod bad_messages;
mod mesh;
mod presence;
mod remote_env;
mod support;
mod up;
