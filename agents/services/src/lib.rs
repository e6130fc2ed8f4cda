//! skillbus-services: the bus processes over the algorithm crates — abstraction selection
//! (`skillbus serve abstraction`, [`abstraction`]) and CST (`skillbus serve cst`, [`cst`]) — and
//! their clients — and the agents of `skillbus agent …` that learn against an environment on
//! the bus ([`agent`]). The algorithm crates stay free of the transport; this crate is their I/O.

pub mod abstraction;
pub mod agent;
pub mod cst;
