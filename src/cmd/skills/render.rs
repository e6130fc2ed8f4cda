//! Rendering library answers for people: aligned tables, a skill's details, trees, and the
//! one-line JSON summaries of `--json`.

use std::collections::HashMap;

use skillbus_bus::msg::{ClassifierKind, SkillRecord, StateFeature, Termination};

/// Prints `rows` under `header`, columns padded to their widest cell (the last unpadded).
pub fn table(header: &[&str], rows: &[Vec<String>]) {
    let mut widths: Vec<usize> = header.iter().map(|h| h.chars().count()).collect();
    for r in rows {
        for (w, c) in widths.iter_mut().zip(r) {
            *w = (*w).max(c.chars().count());
        }
    }
    let line = |cells: Vec<&str>| {
        let n = cells.len();
        let mut s = String::new();
        for (i, (c, w)) in cells.into_iter().zip(&widths).enumerate() {
            if i + 1 == n {
                s.push_str(c);
            } else {
                s.push_str(&format!("{c:<w$}  "));
            }
        }
        println!("{}", s.trim_end());
    };
    line(header.to_vec());
    for r in rows {
        line(r.iter().map(String::as_str).collect());
    }
}

/// `YYYY-MM-DD HH:MM` (UTC) of a Unix time in milliseconds.
pub fn time(ms: u64) -> String {
    let secs = ms / 1000;
    let (days, rem) = (secs / 86_400, secs % 86_400);
    // Civil from days (Howard Hinnant's algorithm).
    let z = days as i64 + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!(
        "{y:04}-{m:02}-{d:02} {:02}:{:02}",
        rem / 3600,
        (rem % 3600) / 60
    )
}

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

/// The details of one version.
pub fn show(r: &SkillRecord, versions: &[u32]) {
    let s = &r.skill;
    let field = |k: &str, v: String| println!("{k:<14}{v}");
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
            ClassifierKind::Always => "always".to_owned(),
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
}

/// Prints skills (parents before children) as indented trees.
pub fn tree(skills: &[SkillRecord]) {
    let ids: std::collections::HashSet<&str> = skills.iter().map(|r| r.skill.id.as_str()).collect();
    let mut children: HashMap<&str, Vec<&SkillRecord>> = HashMap::new();
    let mut roots = Vec::new();
    for r in skills {
        match r.skill.parent.as_deref().filter(|p| ids.contains(p)) {
            Some(p) => children.entry(p).or_default().push(r),
            None => roots.push(r),
        }
    }
    fn walk(
        r: &SkillRecord,
        prefix: &str,
        last: bool,
        top: bool,
        children: &HashMap<&str, Vec<&SkillRecord>>,
        depth: usize,
    ) {
        let s = &r.skill;
        let branch = if top {
            ""
        } else if last {
            "└── "
        } else {
            "├── "
        };
        println!(
            "{prefix}{branch}{} v{} {}{}",
            s.id,
            s.version,
            s.name,
            if r.retired { " (retired)" } else { "" }
        );
        if depth > 64 {
            return;
        }
        let next = if top {
            prefix.to_owned()
        } else {
            format!("{prefix}{}", if last { "    " } else { "│   " })
        };
        if let Some(kids) = children.get(s.id.as_str()) {
            for (i, k) in kids.iter().enumerate() {
                walk(k, &next, i + 1 == kids.len(), false, children, depth + 1);
            }
        }
    }
    for r in roots {
        walk(r, "", true, true, &children, 0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn times_are_utc_calendar_dates() {
        assert_eq!(time(0), "1970-01-01 00:00");
        assert_eq!(time(951_782_400_000), "2000-02-29 00:00");
        assert_eq!(time(1_700_000_000_000), "2023-11-14 22:13");
    }
}
