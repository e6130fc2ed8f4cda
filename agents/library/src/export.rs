//! The JSON export document (`skills export` / `skills import`): the environments and every
//! stored version, with each skill's retired flag, exact to the last bit of every weight.

use serde::{Deserialize, Serialize};
use skillbus_bus::msg::{EnvEntry, SkillRecord};

/// The `format` field of an export document.
pub const FORMAT: &str = "skillbus.library.export";
/// The current document version.
pub const VERSION: u32 = 1;

/// A whole library as JSON.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Export {
    pub format: String,
    pub version: u32,
    pub exported_ms: u64,
    pub envs: Vec<EnvEntry>,
    /// Every version, grouped by skill id, oldest version first.
    pub skills: Vec<SkillRecord>,
}

/// Why an export document cannot be read.
#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    #[error("not a skill library export: {0}")]
    Json(#[from] serde_json::Error),
    #[error("not a skill library export (format {0:?}, expected {FORMAT:?})")]
    Format(String),
    #[error("export version {0} is newer than this skillbus reads ({VERSION})")]
    Version(u32),
}

impl Export {
    pub fn new(envs: Vec<EnvEntry>, mut skills: Vec<SkillRecord>) -> Export {
        skills.sort_by(|a, b| {
            (a.skill.id.as_str(), a.skill.version).cmp(&(b.skill.id.as_str(), b.skill.version))
        });
        Export {
            format: FORMAT.to_owned(),
            version: VERSION,
            exported_ms: crate::now_ms(),
            envs,
            skills,
        }
    }

    pub fn to_json(&self) -> Result<String, serde_json::Error> {
        serde_json::to_string_pretty(self)
    }

    pub fn from_json(text: &str) -> Result<Export, ExportError> {
        let doc: Export = serde_json::from_str(text)?;
        if doc.format != FORMAT {
            return Err(ExportError::Format(doc.format));
        }
        if doc.version > VERSION {
            return Err(ExportError::Version(doc.version));
        }
        Ok(doc)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synth::{pinball_spec, random_skill};

    #[test]
    fn round_trips_every_bit() {
        let skills: Vec<SkillRecord> = (0..20)
            .map(|i| SkillRecord {
                skill: random_skill(&format!("s{i}"), i),
                retired: i % 3 == 0,
                stored_ms: i,
            })
            .collect();
        let envs = vec![EnvEntry {
            name: "pinball".into(),
            spec: pinball_spec(),
            updated_ms: 5,
        }];
        let doc = Export::new(envs, skills);
        let back = Export::from_json(&doc.to_json().unwrap()).unwrap();
        assert_eq!(back, doc);
        assert!(Export::from_json("{\"format\": \"x\"}").is_err());
    }
}
