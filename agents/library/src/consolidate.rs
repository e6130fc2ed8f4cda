//! Reconciling the answers of several replicas: the latest version of each skill wins, pages
//! are merged by id, applicability lists re-ranked, and an error is reported only when no
//! replica answered successfully.

use std::collections::BTreeMap;

use skillbus_bus::msg::{ApplicableList, ApplicableSkill, SkillPage, SkillRecord};

/// Keeps the record with the highest version (ties: the first).
pub fn latest(records: impl IntoIterator<Item = SkillRecord>) -> Option<SkillRecord> {
    records
        .into_iter()
        .fold(None, |best: Option<SkillRecord>, r| match best {
            Some(b) if b.skill.version >= r.skill.version => Some(b),
            _ => Some(r),
        })
}

/// Merges listing pages of several replicas into one page of at most `limit` skills, ordered by
/// id, each at its latest version.
pub fn pages(pages: Vec<SkillPage>, limit: usize) -> SkillPage {
    let more = pages.iter().any(|p| p.next.is_some());
    let total = pages.iter().map(|p| p.total).max().unwrap_or(0);
    let mut by_id: BTreeMap<String, SkillRecord> = BTreeMap::new();
    for r in pages.into_iter().flat_map(|p| p.skills) {
        merge(&mut by_id, r);
    }
    let over = by_id.len() > limit;
    let skills: Vec<SkillRecord> = by_id.into_values().take(limit).collect();
    let count = skills.len() as u64;
    page(skills, more || over, total.max(count))
}

/// A merged page; with `more`, its cursor points past its last skill.
fn page(skills: Vec<SkillRecord>, more: bool, total: u64) -> SkillPage {
    let next = if more {
        skills
            .last()
            .map(|r| crate::params::encode_cursor(&r.skill.id))
    } else {
        None
    };
    SkillPage {
        total,
        skills,
        next,
    }
}

/// Merges listing pages of every version (`versions=true`) of several replicas: each distinct
/// (id, version) once, ordered by id then version, at most `limit` skills.
pub fn history_pages(pages: Vec<SkillPage>, limit: usize) -> SkillPage {
    let more = pages.iter().any(|p| p.next.is_some());
    let total = pages.iter().map(|p| p.total).max().unwrap_or(0);
    let mut by_key: BTreeMap<(String, u32), SkillRecord> = BTreeMap::new();
    for r in pages.into_iter().flat_map(|p| p.skills) {
        by_key
            .entry((r.skill.id.clone(), r.skill.version))
            .or_insert(r);
    }
    let mut ids = 0;
    let mut skills: Vec<SkillRecord> = Vec::new();
    let mut over = false;
    for r in by_key.into_values() {
        if skills.last().is_none_or(|l| l.skill.id != r.skill.id) {
            ids += 1;
            if ids > limit {
                over = true;
                break;
            }
        }
        skills.push(r);
    }
    page(skills, more || over, total.max(ids.min(limit) as u64))
}

/// Merges version histories (or trees) of several replicas, keeping every distinct
/// (id, version) once, in the order of the first page that has it.
pub fn union(pages: Vec<SkillPage>) -> SkillPage {
    let mut seen = std::collections::HashSet::new();
    let mut skills = Vec::new();
    for r in pages.into_iter().flat_map(|p| p.skills) {
        if seen.insert((r.skill.id.clone(), r.skill.version)) {
            skills.push(r);
        }
    }
    SkillPage {
        total: skills.len() as u64,
        skills,
        next: None,
    }
}

/// Merges the applicability lists of several replicas: latest version per skill, best first.
pub fn applicable(lists: Vec<ApplicableList>, limit: usize) -> Option<ApplicableList> {
    let first = lists.first()?;
    let (env, state) = (first.env.clone(), first.state.clone());
    let candidates = lists.iter().map(|l| l.candidates).max().unwrap_or(0);
    let accepted = lists.iter().map(|l| l.accepted).max().unwrap_or(0);
    let mut by_id: BTreeMap<String, ApplicableSkill> = BTreeMap::new();
    for a in lists.into_iter().flat_map(|l| l.skills) {
        match by_id.get(&a.record.skill.id) {
            Some(b) if b.record.skill.version >= a.record.skill.version => {}
            _ => {
                by_id.insert(a.record.skill.id.clone(), a);
            }
        }
    }
    let mut skills: Vec<ApplicableSkill> = by_id.into_values().collect();
    skills.sort_by(|a, b| {
        b.score
            .total_cmp(&a.score)
            .then_with(|| a.record.skill.id.cmp(&b.record.skill.id))
    });
    skills.truncate(limit);
    Some(ApplicableList {
        env,
        state,
        skills,
        candidates,
        accepted,
    })
}

fn merge(by_id: &mut BTreeMap<String, SkillRecord>, r: SkillRecord) {
    match by_id.get(&r.skill.id) {
        Some(b) if b.skill.version >= r.skill.version => {}
        _ => {
            by_id.insert(r.skill.id.clone(), r);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synth::skill;

    fn rec(id: &str, v: u32) -> SkillRecord {
        SkillRecord {
            skill: skill(id, v),
            retired: false,
            stored_ms: 0,
        }
    }

    #[test]
    fn histories_of_replicas_keep_every_version_once_and_page_by_skill() {
        let page = |skills| SkillPage {
            skills,
            total: 3,
            next: None,
        };
        let a = page(vec![rec("a", 1), rec("a", 2), rec("c", 1)]);
        let b = page(vec![rec("a", 1), rec("a", 3), rec("b", 1), rec("c", 1)]);
        let keys = |p: &SkillPage| {
            p.skills
                .iter()
                .map(|r| (r.skill.id.clone(), r.skill.version))
                .collect::<Vec<_>>()
        };
        let all = history_pages(vec![a.clone(), b.clone()], 10);
        let want = [("a", 1), ("a", 2), ("a", 3), ("b", 1), ("c", 1)];
        assert_eq!(keys(&all), want.map(|(i, v)| (i.to_owned(), v)));
        assert_eq!(all.next, None);
        // A limit of two skills keeps a's and b's whole histories and points past b.
        let two = history_pages(vec![a, b], 2);
        assert_eq!(keys(&two).len(), 4);
        assert!(two.next.is_some());
    }

    #[test]
    fn the_latest_version_wins_across_replicas() {
        assert_eq!(
            latest([rec("a", 2), rec("a", 3), rec("a", 1)])
                .unwrap()
                .skill
                .version,
            3
        );
        let a = SkillPage {
            skills: vec![rec("a", 1), rec("c", 2)],
            total: 2,
            next: None,
        };
        let b = SkillPage {
            skills: vec![rec("a", 2), rec("b", 1), rec("d", 1)],
            total: 3,
            next: None,
        };
        let merged = pages(vec![a, b], 3);
        let got: Vec<_> = merged
            .skills
            .iter()
            .map(|r| (r.skill.id.as_str(), r.skill.version))
            .collect();
        assert_eq!(got, [("a", 2), ("b", 1), ("c", 2)]);
        assert!(merged.next.is_some(), "d is on the next page");
    }
}
