//! What a live process says about itself (answered on its presence key).

use serde::{Deserialize, Serialize};

/// A process's self-description, served beside its liveliness token.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct ProcessInfo {
    pub role: String,
    pub instance: String,
    pub host: String,
    pub pid: u32,
    /// Start time, milliseconds since the Unix epoch.
    pub started_ms: u64,
    /// skillbus version of the process.
    pub version: String,
    /// What it serves (`env pinball`, `cst/segment`, `http://127.0.0.1:8080`), as it says.
    #[serde(default)]
    pub serves: Vec<String>,
}
