//! The in-memory applicability index: for each environment, the initiation classifier of the
//! latest version of every active skill, so an `applicable` query evaluates classifiers without
//! touching the database. Derived from the database at open, updated after each commit.

use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::sync::{Arc, RwLock};

use skillbus_bus::msg::Classifier;
use skillbus_learn::classifier::Scorer;

use crate::bank::{Bank, bank_key};

/// What the index keeps of an active skill's latest version.
#[derive(Debug, Clone, PartialEq)]
pub struct IndexEntry {
    pub version: u32,
    pub abstraction: String,
    pub tags: Vec<String>,
    pub initiation: Classifier,
}

/// A bank's key: its degree and the bits of its bounds.
type BankKey = (u32, Vec<(u64, u64)>);

#[derive(Debug, Default)]
struct Inner {
    /// env → id → entry.
    envs: HashMap<String, BTreeMap<String, Arc<IndexEntry>>>,
    /// id → env, to move a skill whose new version names another env.
    env_of: HashMap<String, String>,
    /// env → the banks of its polynomial classifiers (see [`crate::bank`]).
    banks: HashMap<String, HashMap<BankKey, Bank>>,
    /// id → its bank, if it is in one.
    bank_of: HashMap<String, (String, BankKey)>,
    /// env → the ids decided one by one (not in a bank).
    loose: HashMap<String, BTreeSet<String>>,
}

impl Inner {
    /// Takes `id` out of its bank or the loose set.
    fn unbank(&mut self, id: &str) {
        if let Some((env, key)) = self.bank_of.remove(id)
            && let Some(banks) = self.banks.get_mut(&env)
            && let Some(b) = banks.get_mut(&key)
        {
            b.remove(id);
            if b.is_empty() {
                banks.remove(&key);
            }
        }
        for set in self.loose.values_mut() {
            set.remove(id);
        }
    }

    /// Puts `id` of `env` in the bank of its classifier, or in the loose set.
    fn bank(&mut self, env: &str, id: &str, c: &skillbus_bus::msg::Classifier) {
        match bank_key(c) {
            Some(key) => {
                self.banks
                    .entry(env.to_owned())
                    .or_default()
                    .entry(key.clone())
                    .or_default()
                    .upsert(id, c);
                self.bank_of.insert(id.to_owned(), (env.to_owned(), key));
            }
            None => {
                self.loose
                    .entry(env.to_owned())
                    .or_default()
                    .insert(id.to_owned());
            }
        }
    }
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
                    inner.unbank(&id);
                    inner.bank(&env, &id, &entry.initiation);
                    inner
                        .envs
                        .entry(env)
                        .or_default()
                        .insert(id, Arc::new(entry));
                }
                IndexChange::Remove { id } => {
                    inner.unbank(&id);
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
        // at 10 000 skills); only the hits' ids are copied. The banks pass on the rows that
        // may accept; each of those, and each loose classifier, is decided exactly, with the
        // state's features shared by the classifiers of one degree and bounds.
        let mut out = Hits::default();
        let mut scorer = Scorer::new(state);
        self.read(|i| {
            let Some(m) = i.envs.get(env) else { return };
            let wanted = |e: &IndexEntry| {
                abstraction.is_none_or(|a| e.abstraction == a)
                    && tag.is_none_or(|t| e.tags.iter().any(|x| x == t))
            };
            out.candidates = if abstraction.is_none() && tag.is_none() {
                m.len() as u64
            } else {
                m.values().filter(|e| wanted(e)).count() as u64
            };
            let mut decide = |id: &str, out: &mut Hits| {
                let Some(e) = m.get(id) else { return };
                if !wanted(e) {
                    return;
                }
                // Validated at write time; a classifier that cannot take this state is skipped.
                if let Ok((true, s)) = scorer.judge(&e.initiation) {
                    out.hits.push(Hit {
                        id: id.to_owned(),
                        version: e.version,
                        score: s,
                    });
                }
            };
            for bank in i.banks.get(env).into_iter().flat_map(HashMap::values) {
                let phi = match Scorer::new(state).features_for(bank.degree, &bank.bounds) {
                    Some(phi) => phi.to_vec(),
                    None => continue,
                };
                for id in bank.may_accept(&phi) {
                    decide(id, &mut out);
                }
            }
            for id in i.loose.get(env).into_iter().flatten() {
                decide(id, &mut out);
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

    /// Brute force: every entry decided one by one, best first.
    fn exact(entries: &[(String, IndexEntry)], state: &[f64]) -> Vec<(String, u64)> {
        let mut hits: Vec<(String, f64)> = entries
            .iter()
            .filter(|(_, e)| {
                skillbus_learn::classifier::accepts(&e.initiation, state).unwrap_or(false)
            })
            .map(|(id, e)| {
                (
                    id.clone(),
                    skillbus_learn::classifier::score(&e.initiation, state).unwrap(),
                )
            })
            .collect();
        hits.sort_by(|a, b| b.1.total_cmp(&a.1).then_with(|| a.0.cmp(&b.0)));
        hits.into_iter().map(|(id, s)| (id, s.to_bits())).collect()
    }

    #[test]
    fn the_banks_answer_exactly_what_one_by_one_answers() {
        use skillbus_bus::msg::{Classifier, ClassifierKind};
        let mut seed = 11u64;
        let mut next = move || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let index = Index::default();
        let mut entries = Vec::new();
        for i in 0..600 {
            // Balls of every size, some whose boundary passes within rounding of the states
            // below (a decision value near 0), some other bounds, degrees and kinds.
            let mut c = ball_classifier(
                pinball_bounds(),
                &[next(), next(), next(), next()],
                0.05 + next() * 0.5,
            );
            if i % 7 == 0 {
                for w in &mut c.weights {
                    *w *= 1e6;
                }
            }
            if i % 11 == 0 {
                c.max_distance = Some(0.3);
                c.positives = vec![vec![next(), next(), 0.0, 0.0]];
            }
            if i % 13 == 0 {
                c = Classifier::always(pinball_bounds());
            }
            if i % 17 == 0 {
                c = Classifier {
                    kind: ClassifierKind::Svm,
                    degree: 1,
                    bounds: vec![(0.0, 1.0), (0.0, 1.0), (-2.0, 2.0), (-2.0, 2.0)],
                    weights: (0..16).map(|_| next() - 0.5).collect(),
                    max_distance: None,
                    positives: vec![],
                };
            }
            let e = IndexEntry {
                version: 1,
                abstraction: "full".into(),
                tags: vec![],
                initiation: c,
            };
            entries.push((format!("s{i:03}"), e.clone()));
            index.apply([IndexChange::Upsert {
                env: "pb".into(),
                id: format!("s{i:03}"),
                entry: e,
            }]);
        }
        // A skill whose decision value at the first state is exactly 0: it accepts.
        let state0 = [0.5, 0.5, 0.0, 0.0];
        let mut z = entries[1].1.clone();
        let s = skillbus_learn::classifier::score(&z.initiation, &state0).unwrap();
        z.initiation.weights[0] -= s;
        entries[1].1 = z.clone();
        index.apply([IndexChange::Upsert {
            env: "pb".into(),
            id: entries[1].0.clone(),
            entry: z,
        }]);
        // Some removed, one moved to another env and back.
        for k in [5usize, 50, 500] {
            index.apply([IndexChange::Remove {
                id: entries[k].0.clone(),
            }]);
        }
        entries.retain(|(id, _)| !["s005", "s050", "s500"].contains(&id.as_str()));
        index.apply([IndexChange::Upsert {
            env: "other".into(),
            id: "s007".into(),
            entry: entries[6].1.clone(),
        }]);
        index.apply([IndexChange::Upsert {
            env: "pb".into(),
            id: "s007".into(),
            entry: entries[6].1.clone(),
        }]);
        let mut states = vec![state0];
        for _ in 0..200 {
            states.push([next(), next(), next() * 4.0 - 2.0, next() * 4.0 - 2.0]);
        }
        let mut accepted = 0;
        for state in &states {
            let got: Vec<(String, u64)> = index
                .applicable("pb", state, None, None, usize::MAX)
                .hits
                .into_iter()
                .map(|h| (h.id, h.score.to_bits()))
                .collect();
            let want = exact(&entries, state);
            accepted += want.len();
            assert_eq!(got, want, "at {state:?}");
        }
        assert!(accepted > 1000, "{accepted}");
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
