//! The Continuous Playroom (seed §4.2): three effectors, six objects, light and music, 13
//! actions, the 120 task features and the 17-abstraction library of chapter 4.
//!
//! * [`state`]: effectors, objects, the 20-variable state layout and [`Room`];
//! * [`layout`]: the random non-overlapping layout and effector starts of each episode;
//! * [`targets`]: the definition of "over" and the 15 option targets with a shortest-path policy;
//! * [`rules`]: the 13 actions and what moving and interacting do;
//! * [`features`]: the 30 differences, the 120 gated task features and the abstraction library;
//! * [`script`]: a scripted policy that solves every layout;
//! * [`sample`]: sample trajectories of one option target, optimal or random (seed §4.3);
//! * [`env`]: [`Playroom`], the [`skillbus_wire::Env`].

mod env;
pub mod features;
pub mod layout;
pub mod rules;
pub mod sample;
pub mod script;
pub mod state;
pub mod targets;

pub use env::{EFFECTOR_DRAW_RADIUS, Playroom, PlayroomOptions, geometry_of};
pub use features::{abstraction_library, task_features};
pub use rules::{Direction, Event, NUM_ACTIONS, PlayAction, SQUEAK_REWARD, STEP};
pub use sample::{SamplePolicy, option_trajectory};
pub use script::scripted_action;
pub use state::{Effector, Object, Room, STATE_DIM};
pub use targets::{OBJECT_RADIUS, OptionTarget, over, toward};
