//! The in-memory applicability index: for each environment, the initiation classifier of the
//! latest version of every active skill, so an `applicable` query evaluates classifiers without
//! touching the database. Derived from the database at open, updated after each commit.

use std::collections::{BTreeMap, HashMap};
use std::sync::{Arc, RwLock};

use skillbus_bus::msg::Classifier;
use skillbus_learn::classifier::Scorer;

/// What the index keeps of an active skill's latest version.
#[derive(Debug, Clone, PartialEq)]
pub struct IndexEntry {
    pub version: u32,
    pub abstraction: String,
    pub tags: Vec<String>,
    pub initiation: Classifier,
}

#[derive(Debug, Default)]
struct Inner {
    /// env → id → entry.
    envs: HashMap<String, BTreeMap<String, Arc<IndexEntry>>>,
    /// id → env, to move a skill whose new version names another env.
    env_of: HashMap<String, String>,
}

/// A change to apply once its transaction committed.
#[derive(Debug, Clone, PartialEq)]
pub enum IndexChange {
    Upsert {
        env: String,
        id: String,
        entry: IndexEntry,
    },
    Remove {
        id: String,
    },
}

/// One applicable skill found by the index.
#[derive(Debug, Clone, PartialEq)]
pub struct Hit {
    pub id: String,
    pub version: u32,
    pub score: f64,
}

/// The result of evaluating every candidate.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Hits {
    pub hits: Vec<Hit>,
    pub candidates: u64,
    pub accepted: u64,
}

/// Shared, thread-safe applicability index.
#[derive(Debug, Default)]
pub struct Index {
    inner: RwLock<Inner>,
}

impl Index {
    /// Applies committed changes.
    pub fn apply(&self, changes: impl IntoIterator<Item = IndexChange>) {
        let mut inner = match self.inner.write() {
            Ok(g) => g,
            Err(poisoned) => poisoned.into_inner(),
        };
        for change in changes {
            match change {
                IndexChange::Upsert { env, id, entry } => {
                    if let Some(old) = inner.env_of.insert(id.clone(), env.clone())
                        && old != env
                        && let Some(m) = inner.envs.get_mut(&old)
                    {
                        m.remove(&id);
                    }
                    inner
                        .envs
                        .entry(env)
                        .or_default()
                        .insert(id, Arc::new(entry));
                }
                IndexChange::Remove { id } => {
                    if let Some(env) = inner.env_of.remove(&id)
                        && let Some(m) = inner.envs.get_mut(&env)
                    {
                        m.remove(&id);
                    }
                }
            }
        }
    }

    /// Active skills indexed for `env`.
    pub fn len(&self, env: &str) -> usize {
        self.read(|i| i.envs.get(env).map_or(0, BTreeMap::len))
    }

    /// Every active skill of `env` (optionally of one abstraction / with one tag) whose
    /// initiation classifier accepts `state`, best score first (ties by id), at most `limit`.
    pub fn applicable(
        &self,
        env: &str,
        state: &[f64],
        abstraction: Option<&str>,
        tag: Option<&str>,
        limit: usize,
    ) -> Hits {
        // Evaluated under the read lock (writers wait for one pass, well under a millisecond
        // at 10 000 skills); only the hits' ids are copied. One evaluation per candidate, the
        // state's features shared by the candidates with the same degree and bounds.
        let mut out = Hits::default();
        let mut scorer = Scorer::new(state);
        self.read(|i| {
            let Some(m) = i.envs.get(env) else { return };
            for (id, e) in m {
                if abstraction.is_some_and(|a| e.abstraction != a)
                    || tag.is_some_and(|t| !e.tags.iter().any(|x| x == t))
                {
                    continue;
                }
                out.candidates += 1;
                // Validated at write time; a classifier that cannot take this state is skipped.
                if let Ok((true, s)) = scorer.judge(&e.initiation) {
                    out.hits.push(Hit {
                        id: id.clone(),
                        version: e.version,
                        score: s,
                    });
                }
            }
        });
        out.accepted = out.hits.len() as u64;
        out.hits
            .sort_by(|a, b| b.score.total_cmp(&a.score).then_with(|| a.id.cmp(&b.id)));
        out.hits.truncate(limit);
        out
    }

    fn read<T>(&self, f: impl FnOnce(&Inner) -> T) -> T {
        match self.inner.read() {
            Ok(g) => f(&g),
            Err(poisoned) => f(&poisoned.into_inner()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synth::{ball_classifier, pinball_bounds};

    fn entry(center: f64, radius: f64, tags: &[&str]) -> IndexEntry {
        IndexEntry {
            version: 1,
            abstraction: "full".into(),
            tags: tags.iter().map(|t| (*t).to_owned()).collect(),
            initiation: ball_classifier(pinball_bounds(), &[center; 4], radius),
        }
    }

    #[test]
    fn best_first_filtered_and_moved_between_envs() {
        let index = Index::default();
        let up = |env: &str, id: &str, e| IndexChange::Upsert {
            env: env.into(),
            id: id.into(),
            entry: e,
        };
        index.apply([
            up("pb", "wide", entry(0.5, 0.5, &["a"])),
            up("pb", "narrow", entry(0.5, 0.1, &[])),
            up("pb", "far", entry(0.1, 0.05, &["a"])),
        ]);
        let state = [0.5, 0.5, 0.0, 0.0];
        let hits = index.applicable("pb", &state, None, None, 10);
        let ids: Vec<_> = hits.hits.iter().map(|h| h.id.as_str()).collect();
        assert_eq!(ids, ["wide", "narrow"], "the larger margin first");
        assert_eq!((hits.candidates, hits.accepted), (3, 2));
        let tagged = index.applicable("pb", &state, None, Some("a"), 10);
        assert_eq!(tagged.hits.len(), 1);
        assert_eq!(index.applicable("pb", &state, None, None, 1).hits.len(), 1);
        index.apply([up("other", "wide", entry(0.5, 0.5, &[]))]);
        assert_eq!(index.len("pb"), 2);
        assert_eq!(index.len("other"), 1);
        index.apply([IndexChange::Remove { id: "wide".into() }]);
        assert_eq!(index.len("other"), 0);
    }
}
