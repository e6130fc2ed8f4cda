//! skillbus-demo: demonstrators — planners that produce good solution trajectories where the
//! seed used a human expert (seed §5.3: "a planner" stands in for the demonstrator).
//!
//! - [`Snapshot`]: an environment that can save and restore its exact run-time state, so a
//!   planner can simulate ahead on it and come back ([`skillbus_sim::Pinball`] implements it);
//! - [`Planner`]: model-predictive control with the cross-entropy method over discrete action
//!   sequences, for any `Env + Snapshot`, with a caller-given value for the state a rollout
//!   ends in;
//! - [`DistanceField`]: shortest-path distances to a goal over the free cells of a grid
//!   (Dijkstra), the rollout value where the goal is beyond the horizon;
//! - [`PinballDemonstrator`]: the two together on a Pinball table, producing
//!   [`Trajectory`](skillbus_wire::msg::Trajectory)s from each start point, deterministic per seed.
//!
//! No I/O: the CLI (`skillbus demo pinball`) writes the files.

mod distance;
mod error;
mod pinball;
mod planner;
mod snapshot;
mod table;

pub use distance::DistanceField;
pub use error::DemoError;
pub use pinball::{DemoConfig, Demonstration, PinballDemonstrator};
pub use planner::{Planner, PlannerConfig};
pub use snapshot::Snapshot;
pub use table::free_space;
