//! Options (seed §2.1.3, §3.2): temporally extended actions with their own policy over their own
//! abstraction, an initiation set, a termination condition and the option reward R + c·T
//! (eq. 3.2); and an agent whose action set grows as options are admitted.

mod agent;
mod intra;
mod option;
mod policy;
mod reward;
mod termination;

pub use agent::{
    Choice, Decision, EndReason, Observed, OptionAgent, OptionAgentConfig, OptionEnd, OptionLinks,
    TakenOption,
};
pub use intra::intra_option_update;
pub use option::SkillOption;
pub use policy::{OptionPolicy, OptionPolicyConfig};
pub use reward::option_reward;
pub use termination::{EpisodeEnd, FnTermination, InRegion, Termination};
