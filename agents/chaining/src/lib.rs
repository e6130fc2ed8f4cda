//! skillbus-chaining: skill chaining (seed ch. 3, §3.2–3.3.1): options created to reach target
//! events, chained and branched into skill trees. No I/O.
//!
//! * [`config`]: Table 3.1 as data, settable from TOML.
//! * [`tree`]: the target-event list and each option's stage (gestating, learning its
//!   initiation set, converged), parent and siblings.
//! * [`agent`]: the agent — event triggers, option creation, gestation, admission with the
//!   best triggering Q, initiation-set labelling and convergence.
//! * [`initiation`]: an admitted option's initiation set: the logistic classifier, and before
//!   its first success the neighbourhood of the states its target was triggered from.
//! * [`episode`]: one episode on any `Env`, with an optional trace of who chose each step.
//! * [`skills`]: converged options as wire `SkillDef`s.
//! * [`given`]: options made elsewhere (e.g. by CST from demonstrations) as [`LearnedOptions`].

pub mod agent;
pub mod config;
pub mod episode;
pub mod error;
pub mod given;
pub mod initiation;
pub mod skills;
pub mod tree;

pub use agent::{ChainingAgent, LearnedOptions, TreeChanges};
pub use config::{ChainingConfig, InitialValue, OffPolicy};
pub use episode::{EpisodeReport, StepSplit, TracePoint};
pub use error::ChainingError;
pub use given::GivenOption;
pub use skills::Announcer;
pub use tree::{SkillNode, SkillTree, Stage, Target, TargetEvent};
