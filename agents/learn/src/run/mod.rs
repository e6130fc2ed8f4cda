//! The learner side of an experiment run: what a run is given ([`RunContext`]), what it reports
//! per episode ([`EpisodeRecord`]), the [`Learner`] trait and a named [`Condition`], and the
//! run seeds. Pure; `skillbus-experiments` runs conditions and writes their CSVs.

mod learner;
mod seed;

pub use learner::{BoxError, Condition, EpisodeRecord, FnLearner, Learner, RunContext};
pub use seed::{run_seed, splitmix64_mix};
