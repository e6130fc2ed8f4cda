//! Counters of refused and duplicate writes, logging the first refusal of each kind from each
//! source (later ones are counted, and logged at debug level).

use std::collections::HashSet;
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};

use crate::Rejection;

/// Refusals by kind, and duplicates.
#[derive(Debug)]
pub struct Counters {
    rejected: Vec<AtomicU64>,
    duplicates: AtomicU64,
    logged: Mutex<HashSet<(String, &'static str)>>,
}

impl Default for Counters {
    fn default() -> Self {
        Counters {
            rejected: Rejection::KINDS.iter().map(|_| AtomicU64::new(0)).collect(),
            duplicates: AtomicU64::new(0),
            logged: Mutex::default(),
        }
    }
}

impl Counters {
    /// Counts (and maybe logs) a refusal of a write from `source`.
    pub fn reject(&self, source: &str, rejection: &Rejection) {
        let kind = rejection.kind();
        if let Some(i) = Rejection::KINDS.iter().position(|k| *k == kind)
            && let Some(c) = self.rejected.get(i)
        {
            c.fetch_add(1, Ordering::Relaxed);
        }
        let first = match self.logged.lock() {
            Ok(mut seen) => seen.insert((source.to_owned(), kind)),
            Err(_) => false,
        };
        if first {
            tracing::warn!(%source, "refused a skill ({kind}; further ones of this kind from this source are counted): {rejection}");
        } else {
            tracing::debug!(%source, "refused a skill ({kind}): {rejection}");
        }
    }

    pub fn duplicate(&self) {
        self.duplicates.fetch_add(1, Ordering::Relaxed);
    }

    pub fn duplicates(&self) -> u64 {
        self.duplicates.load(Ordering::Relaxed)
    }

    /// Refusals by kind, with `undecodable` added to the counted ones (those the bus endpoints
    /// refused before the store saw them).
    pub fn rejected(&self, undecodable: u64) -> Vec<(String, u64)> {
        Rejection::KINDS
            .iter()
            .zip(&self.rejected)
            .map(|(k, c)| {
                let mut n = c.load(Ordering::Relaxed);
                if *k == "undecodable" {
                    n += undecodable;
                }
                ((*k).to_owned(), n)
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refusals_are_counted_by_kind_with_the_bus_undecodables() {
        let c = Counters::default();
        c.reject("a", &Rejection::UnknownEnv("x".into()));
        c.reject("a", &Rejection::UnknownEnv("x".into()));
        c.reject("b", &Rejection::Undecodable("bad".into()));
        c.duplicate();
        let counts = c.rejected(3);
        let n = |k: &str| counts.iter().find(|(x, _)| x == k).map(|(_, n)| *n);
        assert_eq!(n("unknown_env"), Some(2));
        assert_eq!(n("undecodable"), Some(4));
        assert_eq!(n("non_finite"), Some(0));
        assert_eq!(counts.len(), Rejection::KINDS.len());
        assert_eq!(c.duplicates(), 1);
    }
}
