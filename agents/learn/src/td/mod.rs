//! Temporal-difference control with linear function approximation (seed §2.1.1, §2.1.3):
//! Sarsa(λ) and Watkins's Q(λ), replacing or accumulating traces, ε-greedy exploration with a
//! seeded RNG, SMDP updates for temporally extended actions.

mod config;
mod control;
mod explore;
mod smdp;
mod traces;

pub use config::{Method, TdConfig, TraceKind};
pub use control::TdControl;
pub use explore::{Choice, epsilon_greedy, greedy};
pub use smdp::{SmdpReturn, discount, smdp_target};
pub use traces::FLUSH;

#[cfg(test)]
mod tests;
