//! Whole answers of `skills ls`, `tree`, `applicable`, `envs`, `stats`, `retire`, `export` and
//! `import` as the text printed: a JSON object per line with `--json`, else a table or a line.

use std::convert::Infallible;
use std::path::Path;

use serde::Serialize;
use skillbus_bus::msg::{ApplicableList, EnvEntry, LibraryStats, PutAck, SkillRecord};

use super::rows::{
    APPLICABLE_HEADER, ENVS_HEADER, LIST_HEADER, STATS_HEADER, applicable_row, applicable_summary,
    env_row, list_row, stats_row, summary,
};
use super::table;
use crate::service::{Exported, Imported};

/// One JSON line per item, or the table of their rows.
fn listing<T, E>(
    items: &[T],
    json: bool,
    to_json: impl Fn(&T) -> Result<String, E>,
    header: &[&str],
    row: impl Fn(&T) -> Vec<String>,
) -> Result<String, E> {
    if !json {
        return Ok(table(header, &items.iter().map(row).collect::<Vec<_>>()));
    }
    let mut out = String::new();
    for i in items {
        out.push_str(&to_json(i)?);
        out.push('\n');
    }
    Ok(out)
}

fn serialized<T: Serialize>(item: &T) -> Result<String, serde_json::Error> {
    serde_json::to_string(item)
}

/// `skills ls`: the summaries (no weights), or the table.
pub fn skills(skills: &[SkillRecord], json: bool) -> String {
    let to_json = |r: &_| Ok::<_, Infallible>(summary(r).to_string());
    let lines = listing(skills, json, to_json, LIST_HEADER, list_row);
    lines.unwrap_or_else(|never| match never {})
}

/// `skills tree`: the summaries parents first, or the indented trees.
pub fn trees(skills: &[SkillRecord], json: bool) -> String {
    if json {
        skills.iter().map(|r| format!("{}\n", summary(r))).collect()
    } else {
        super::tree(skills)
    }
}

/// `skills applicable`: the summaries with their scores, or the table.
pub fn applicable(list: &ApplicableList, json: bool) -> String {
    let to_json = |s: &_| Ok::<_, Infallible>(applicable_summary(s).to_string());
    let lines = listing(
        &list.skills,
        json,
        to_json,
        APPLICABLE_HEADER,
        applicable_row,
    );
    lines.unwrap_or_else(|never| match never {})
}

/// The line under the table of `skills applicable` (printed to stderr).
pub fn applicable_note(list: &ApplicableList) -> String {
    format!(
        "{} of {} active skills of {} accept the state",
        list.accepted, list.candidates, list.env
    )
}

/// `skills envs`.
pub fn envs(envs: &[EnvEntry], json: bool) -> Result<String, serde_json::Error> {
    listing(envs, json, serialized, ENVS_HEADER, env_row)
}

/// `skills stats`.
pub fn stats(stats: &[LibraryStats], json: bool) -> Result<String, serde_json::Error> {
    listing(stats, json, serialized, STATS_HEADER, stats_row)
}

/// `skills retire`'s line.
pub fn retired(ack: &PutAck) -> String {
    let again = if ack.duplicate {
        ", already retired"
    } else {
        ""
    };
    format!(
        "retired {} (up to version {}{again}) on store {}",
        ack.id, ack.version, ack.store
    )
}

impl Exported {
    /// `skills export`'s line, the document written to `file`.
    pub fn line(&self, file: &Path) -> String {
        format!(
            "exported {} versions of {} skills and {} envs to {}",
            self.doc.skills.len(),
            self.skills,
            self.doc.envs.len(),
            file.display()
        )
    }
}

impl Imported {
    /// `skills import`'s line, the document read from `file`.
    pub fn line(&self, file: &Path) -> String {
        format!(
            "imported {}: {} versions stored, {} already present, {} refused, {} retired",
            file.display(),
            self.stored,
            self.present,
            self.refused.len(),
            self.retired
        )
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use crate::synth::skill;

    #[test]
    fn a_listing_is_a_table_or_a_json_line_per_skill() {
        let records: Vec<SkillRecord> = ["a", "b"]
            .iter()
            .map(|id| SkillRecord {
                skill: skill(id, 2),
                retired: false,
                stored_ms: 0,
            })
            .collect();
        let text = skills(&records, false);
        assert!(text.starts_with("ID  VER  NAME"), "{text}");
        assert_eq!(text.lines().count(), 3);
        let json = skills(&records, true);
        let first: serde_json::Value = serde_json::from_str(json.lines().next().unwrap()).unwrap();
        assert_eq!(
            (first["id"].as_str(), first["version"].as_u64()),
            (Some("a"), Some(2))
        );
        assert_eq!(json.lines().count(), 2);
        let ack = PutAck {
            id: "a".into(),
            version: 3,
            duplicate: true,
            store: "s1".into(),
        };
        assert_eq!(
            retired(&ack),
            "retired a (up to version 3, already retired) on store s1"
        );
    }
}
