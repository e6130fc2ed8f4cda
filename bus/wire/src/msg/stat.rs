//! Per-episode learning statistics published by agents.

use serde::{Deserialize, Serialize};

/// One finished episode of one run of an agent.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct EpisodeStat {
    pub agent: String,
    pub run: u32,
    pub episode: u64,
    /// Undiscounted return of the episode.
    pub ret: f64,
    pub steps: u64,
    /// How often each option (by skill id) was invoked; primitive actions are not listed.
    pub options_used: Vec<(String, u32)>,
    /// Attempts at this episode that a lost simulator cut short before it completed (the agent
    /// waited, reconnected and started the episode afresh); 0 when nothing went wrong.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub interrupted: u32,
}

fn is_zero(n: &u32) -> bool {
    *n == 0
}
