//! The details of one stored skill version (`skills show`).

use std::fmt::Write as _;

use skillbus_bus::msg::{ClassifierKind, SkillRecord, StateFeature, Termination};

use super::time;

/// The details of one version, a `key  value` line per field; `versions` are the stored
/// versions of the skill (none: not shown).
pub fn show(r: &SkillRecord, versions: &[u32]) -> String {
    let s = &r.skill;
    let mut out = String::new();
    let mut field = |k: &str, v: String| {
        let _ = writeln!(out, "{k:<14}{v}");
    };
    field("id", s.id.clone());
    field("name", s.name.clone());
    field(
        "version",
        format!(
            "{}{}",
            s.version,
            if versions.is_empty() {
                String::new()
            } else {
                format!(
                    " (stored: {})",
                    versions
                        .iter()
                        .map(u32::to_string)
                        .collect::<Vec<_>>()
                        .join(", ")
                )
            }
        ),
    );
    field(
        "status",
        if r.retired { "retired" } else { "active" }.into(),
    );
    field("env", s.env.clone());
    field("parent", s.parent.clone().unwrap_or_else(|| "-".into()));
    field(
        "tags",
        if s.tags.is_empty() {
            "-".into()
        } else {
            s.tags.join(", ")
        },
    );
    field("agent", s.provenance.agent.clone());
    if !s.provenance.trajectories.is_empty() {
        field("trajectories", s.provenance.trajectories.join(", "));
    }
    if !s.provenance.note.is_empty() {
        field("note", s.provenance.note.clone());
    }
    field("created", time(s.created_ms));
    field("stored", time(r.stored_ms));
    let a = &s.abstraction;
    let features: Vec<String> = a.features.iter().map(StateFeature::to_string).collect();
    field(
        "abstraction",
        format!(
            "{} over [{}], actions {}",
            a.name,
            features.join(", "),
            a.actions
                .as_ref()
                .map(|v| format!("{v:?}"))
                .unwrap_or_else(|| "all".into())
        ),
    );
    let p = &s.policy;
    field(
        "policy",
        format!(
            "Fourier order {} ({:?}), {} actions x {} weights",
            p.fourier.order,
            p.fourier.kind,
            p.weights.len(),
            p.weights.first().map_or(0, Vec::len)
        ),
    );
    let c = &s.initiation;
    field(
        "initiation",
        match c.kind {
            ClassifierKind::Always => match c.max_distance {
                None => "always".to_owned(),
                Some(d) => format!(
                    "within {d:.3} of one of {} demonstrated states",
                    c.positives.len()
                ),
            },
            k => format!(
                "{k:?}, degree {} over {} inputs, {} weights{}",
                c.degree,
                c.inputs(),
                c.weights.len(),
                c.max_distance
                    .map(|d| format!(", within {d} of {} positives", c.positives.len()))
                    .unwrap_or_default()
            ),
        },
    );
    field(
        "termination",
        match &s.termination {
            Termination::Goal => "the task's goal".to_owned(),
            Termination::InitiationOf(id) => format!("reaching the initiation set of {id}"),
            Termination::Region(c) => format!("a region ({:?}, degree {})", c.kind, c.degree),
        },
    );
    out
}
