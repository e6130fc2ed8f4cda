//! skillbus-test-support: what the tests that cross the transport share — real `skillbus`
//! processes joined to a hub session ([`Hub`], [`Proc`]), two in-process sessions on loopback
//! ([`loopback_pair`]), test hosts in network namespaces with partitions and slow links
//! ([`Hosts`]), a subscriber that collects what it hears ([`collect`]), and the
//! fixtures of `skillbus-fixtures`, re-exported. A failure here is a test failure, so the
//! helpers panic with what they saw rather than return errors.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod collect;
mod loopback;
mod netns;
mod process;
mod relay;

pub use collect::{Collected, collect};
pub use loopback::loopback_pair;
pub use netns::Hosts;
pub use process::{
    Hub, Proc, WAIT, eventually, skillbus_binary, unique_namespace, well_known_port,
};
pub use relay::{Relay, delay_relay};
pub use skillbus_fixtures as fixtures;
