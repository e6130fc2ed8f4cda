//! Skills drawn as indented trees (`skills tree`).

use std::collections::{HashMap, HashSet};
use std::fmt::Write as _;

use skillbus_bus::msg::SkillRecord;

/// Skills (parents before children) as indented trees, a line per skill; a skill whose parent
/// is not among `skills` is a root.
pub fn tree(skills: &[SkillRecord]) -> String {
    let ids: HashSet<&str> = skills.iter().map(|r| r.skill.id.as_str()).collect();
    let mut children: HashMap<&str, Vec<&SkillRecord>> = HashMap::new();
    let mut roots = Vec::new();
    for r in skills {
        match r.skill.parent.as_deref().filter(|p| ids.contains(p)) {
            Some(p) => children.entry(p).or_default().push(r),
            None => roots.push(r),
        }
    }
    let mut out = String::new();
    for r in roots {
        walk(&mut out, r, "", true, true, &children, 0);
    }
    out
}

fn walk(
    out: &mut String,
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
    let _ = writeln!(
        out,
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
            walk(
                out,
                k,
                &next,
                i + 1 == kids.len(),
                false,
                children,
                depth + 1,
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synth::skill;

    fn record(id: &str, parent: Option<&str>, retired: bool) -> SkillRecord {
        let mut s = skill(id, 1);
        s.name = format!("{id}-name");
        s.parent = parent.map(str::to_owned);
        SkillRecord {
            skill: s,
            retired,
            stored_ms: 0,
        }
    }

    #[test]
    fn children_hang_under_their_parents_and_orphans_are_roots() {
        let skills = [
            record("root", None, false),
            record("a", Some("root"), false),
            record("b", Some("root"), true),
            record("a1", Some("a"), false),
            record("lost", Some("elsewhere"), false),
        ];
        assert_eq!(
            tree(&skills),
            "root v1 root-name\n\
             ├── a v1 a-name\n\
             │   └── a1 v1 a1-name\n\
             └── b v1 b-name (retired)\n\
             lost v1 lost-name\n"
        );
    }
}
