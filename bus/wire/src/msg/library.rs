//! Skill library messages: stored skill versions, pages of them, applicability answers,
//! write acknowledgements, registered environments, the replication log and store statistics.

use serde::{Deserialize, Serialize};

use super::env::EnvSpec;
use super::skill::SkillDef;

/// One stored version of a skill, as the library returns it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct SkillRecord {
    /// The definition, with the version it is stored under.
    pub skill: SkillDef,
    /// The skill (its id, not only this version) is retired: a delete on `skills/{id}` covered
    /// its latest version. Retired skills keep their history and are left out of listings and
    /// applicability by default.
    pub retired: bool,
    /// When the answering store committed this version, milliseconds since the Unix epoch.
    pub stored_ms: u64,
}

/// A page of skills (a listing, a skill's versions, or a tree).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize, schemars::JsonSchema)]
pub struct SkillPage {
    pub skills: Vec<SkillRecord>,
    /// How many skills match the query in all (over every page).
    pub total: u64,
    /// Opaque cursor for the next page (`after=` parameter); `None` on the last page.
    pub next: Option<String>,
}

/// A skill whose initiation set contains the queried state, with its classifier's decision
/// value (`+∞` for a classifier that accepts everywhere).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct ApplicableSkill {
    pub record: SkillRecord,
    pub score: f64,
}

/// The skills applicable at a state, best (highest score) first.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize, schemars::JsonSchema)]
pub struct ApplicableList {
    pub env: String,
    pub state: Vec<f64>,
    pub skills: Vec<ApplicableSkill>,
    /// Active skills of the environment that were evaluated.
    pub candidates: u64,
    /// Of those, how many accepted the state (may exceed `skills.len()` when limited).
    pub accepted: u64,
}

/// The answer to an acknowledged write (`library/put`, `library/retire/{id}`): sent only after
/// the store committed it durably.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct PutAck {
    pub id: String,
    /// The stored version (for a retirement: the latest version it covers).
    pub version: u32,
    /// The store already had exactly this version (a retried write); nothing changed.
    pub duplicate: bool,
    /// Id of the store that committed it.
    pub store: String,
}

/// An environment the library knows, with the spec skills of it are validated against.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct EnvEntry {
    pub name: String,
    pub spec: EnvSpec,
    pub updated_ms: u64,
}

/// Every environment a store knows.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize, schemars::JsonSchema)]
pub struct EnvList {
    pub envs: Vec<EnvEntry>,
}

/// One entry of a store's replication log, in the store's own commit order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub enum LogEntry {
    /// A version was stored.
    Version { seq: u64, record: Box<SkillRecord> },
    /// A skill was retired, up to and including version `up_to`.
    Retire {
        seq: u64,
        id: String,
        up_to: u32,
        at_ms: u64,
    },
}

impl LogEntry {
    /// Position in the store's log.
    pub fn seq(&self) -> u64 {
        match self {
            LogEntry::Version { seq, .. } | LogEntry::Retire { seq, .. } => *seq,
        }
    }
}

/// A page of a store's log after a given position (`library/log/{store}?after=N`).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize, schemars::JsonSchema)]
pub struct LogPage {
    pub store: String,
    pub entries: Vec<LogEntry>,
    /// The store's last log position when it answered.
    pub head: u64,
    /// More entries follow the last one of this page.
    pub more: bool,
}

/// What one store holds and has refused (`library/stats`; every store answers).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize, schemars::JsonSchema)]
pub struct LibraryStats {
    pub store: String,
    /// Skills (ids), of which `retired` are retired.
    pub skills: u64,
    pub retired: u64,
    /// Stored versions over all skills.
    pub versions: u64,
    pub envs: u64,
    /// Last position of the store's log.
    pub log_head: u64,
    /// Refused writes by kind (`undecodable`, `non_finite`, `policy_shape`, …).
    pub rejected: Vec<(String, u64)>,
    /// Writes that were already stored (retries, replicas' echoes).
    pub duplicates: u64,
    pub started_ms: u64,
}
