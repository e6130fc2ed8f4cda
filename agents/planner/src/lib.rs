//! skillbus-planner: the Red Room robot's task-level learner (seed §6.1.1) and the agent that
//! runs it; no I/O.
//!
//! * [`state`]: the abstract state (room bits, position, endpoint position) and task actions;
//! * [`model`]: the MDP model learned from experience (counts, durations);
//! * [`planner`]: dynamic programming on the model, optimistic values;
//! * [`skill`]: acquired manipulation skills as linear splines;
//! * [`agent`]: [`TaskAgent`], which runs the planner's choices as controllers on any `Env`;
//! * [`acquire`]: skills from the agent's own solutions (what CST segments, the skills kept).

pub mod acquire;
pub mod agent;
pub mod model;
pub mod planner;
pub mod skill;
pub mod state;

pub use acquire::{RunSeeds, acquired_skills, seed_cst_params, segmentable, transferable};
pub use agent::{Decision, Episode, TaskAgent};
pub use planner::{MANIPULATION_PRIOR, Planner, PlannerConfig};
pub use skill::SplineSkill;
pub use state::{Position, TaskAction, TaskState};
