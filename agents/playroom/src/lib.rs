//! skillbus-playroom: agents for the Continuous Playroom (seed §4.2.1–4.2.2): options for
//! moving each effector over each object, learned with no abstraction, the correct one given,
//! or one chosen by abstraction selection. No I/O.
//!
//! * [`kind`]: the four option-learning kinds of seed Fig. 4.9; [`config`]: §4.2.2's
//!   parameters.
//! * [`policy`]: an option's policy (Sarsa(λ) over its abstraction, or the optimal one).
//! * [`skill`]: one option: initiation, termination, executions, and its selection session
//!   with the commitment rule.
//! * [`sessions`]: the factory options get their selection sessions from (in process here,
//!   the bus service elsewhere).
//! * [`agent`]: the task-level agent that creates options when targets are first reached;
//!   [`episode`]: one episode on any `Env`.
//! * [`single`]: one option learned on its own (seed Fig. 4.8).

pub mod agent;
pub mod config;
pub mod episode;
pub mod error;
pub mod kind;
pub mod policy;
pub mod sessions;
pub mod single;
pub mod skill;
pub mod task_basis;

pub use agent::{EpisodeChanges, PlayroomAgent};
pub use config::{
    DEFAULT_PER_EPISODE, OptionActions, OptionLearning, PlayroomConfig, Sarsa, SelectionSettings,
};
pub use episode::EpisodeReport;
pub use error::PlayroomError;
pub use kind::OptionKind;
pub use policy::SkillPolicy;
pub use sessions::{SessionFactory, local_sessions};
pub use single::{SkillLearner, SkillStart};
pub use skill::{Skill, Switch};
pub use task_basis::{TaskBasis, TaskFeatures};
