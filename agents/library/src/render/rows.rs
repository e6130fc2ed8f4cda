//! The rows of the `skills` tables (list, applicable, envs, stats) and their `--json` lines.

use skillbus_bus::msg::{ApplicableSkill, EnvEntry, LibraryStats, SkillRecord};

use super::time;

/// The columns of `skills ls`.
pub const LIST_HEADER: &[&str] = &[
    "ID",
    "VER",
    "NAME",
    "ENV",
    "ABSTRACTION",
    "PARENT",
    "TAGS",
    "AGENT",
    "CREATED",
    "STATUS",
];

/// The columns of `skills applicable`.
pub const APPLICABLE_HEADER: &[&str] = &["SCORE", "ID", "VER", "NAME", "ABSTRACTION", "PARENT"];

/// The columns of `skills envs`.
pub const ENVS_HEADER: &[&str] = &["ENV", "KIND", "VARIABLES", "UPDATED"];

/// The columns of `skills stats`.
pub const STATS_HEADER: &[&str] = &[
    "STORE",
    "SKILLS",
    "RETIRED",
    "VERSIONS",
    "ENVS",
    "DUPLICATES",
    "REFUSED",
];

/// The row of `skills ls`.
pub fn list_row(r: &SkillRecord) -> Vec<String> {
    let s = &r.skill;
    vec![
        s.id.clone(),
        s.version.to_string(),
        s.name.clone(),
        s.env.clone(),
        s.abstraction.name.clone(),
        s.parent.clone().unwrap_or_else(|| "-".into()),
        if s.tags.is_empty() {
            "-".into()
        } else {
            s.tags.join(",")
        },
        s.provenance.agent.clone(),
        time(s.created_ms),
        if r.retired { "retired" } else { "active" }.into(),
    ]
}

/// The row of `skills applicable`.
pub fn applicable_row(s: &ApplicableSkill) -> Vec<String> {
    let k = &s.record.skill;
    vec![
        format!("{:.4}", s.score),
        k.id.clone(),
        k.version.to_string(),
        k.name.clone(),
        k.abstraction.name.clone(),
        k.parent.clone().unwrap_or_else(|| "-".into()),
    ]
}

/// The row of `skills envs`.
pub fn env_row(e: &EnvEntry) -> Vec<String> {
    vec![
        e.name.clone(),
        e.spec.kind.clone(),
        e.spec
            .variables
            .iter()
            .map(|v| v.name.as_str())
            .collect::<Vec<_>>()
            .join(","),
        time(e.updated_ms),
    ]
}

/// The row of `skills stats`: refusals as `kind=n`, the kinds never refused left out.
pub fn stats_row(s: &LibraryStats) -> Vec<String> {
    let refused: Vec<String> = s
        .rejected
        .iter()
        .filter(|(_, n)| *n > 0)
        .map(|(k, n)| format!("{k}={n}"))
        .collect();
    vec![
        s.store.clone(),
        s.skills.to_string(),
        s.retired.to_string(),
        s.versions.to_string(),
        s.envs.to_string(),
        s.duplicates.to_string(),
        if refused.is_empty() {
            "-".into()
        } else {
            refused.join(",")
        },
    ]
}

/// The `--json` line of a listing: everything but the weights.
pub fn summary(r: &SkillRecord) -> serde_json::Value {
    let s = &r.skill;
    serde_json::json!({
        "id": s.id,
        "version": s.version,
        "name": s.name,
        "env": s.env,
        "abstraction": s.abstraction.name,
        "parent": s.parent,
        "tags": s.tags,
        "agent": s.provenance.agent,
        "created_ms": s.created_ms,
        "stored_ms": r.stored_ms,
        "retired": r.retired,
    })
}

/// The `--json` line of `skills applicable`: the summary and the score (`"inf"` when infinite).
pub fn applicable_summary(s: &ApplicableSkill) -> serde_json::Value {
    let mut v = summary(&s.record);
    v["score"] = if s.score.is_finite() {
        serde_json::json!(s.score)
    } else {
        serde_json::json!("inf")
    };
    v
}
