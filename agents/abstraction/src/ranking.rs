//! The ranking of a library after some trajectories: each abstraction's fit and BIC, the
//! posterior over abstractions, and the choice with its initial value function.

use crate::error::SelectError;
use crate::fit::Fit;
use crate::initial::InitialValue;
use crate::posterior::{Prior, log_posterior};

/// One abstraction's line of the ranking.
#[derive(Debug, Clone, PartialEq)]
pub struct RankEntry {
    pub name: String,
    /// |Φ_i| of the selection basis.
    pub features: usize,
    /// The fit, or why this abstraction could not be scored (it then has posterior 0).
    pub fit: Result<Fit, SelectError>,
    /// ln P(M_i | D).
    pub log_posterior: f64,
    /// P(M_i | D).
    pub posterior: f64,
}

impl RankEntry {
    /// BIC, −∞ when not scored.
    pub fn bic(&self) -> f64 {
        self.fit.as_ref().map_or(f64::NEG_INFINITY, |f| f.bic)
    }
}

/// Every abstraction of the library, in library order, scored on the same data.
#[derive(Debug, Clone, PartialEq)]
pub struct Ranking {
    pub entries: Vec<RankEntry>,
    /// m, the samples every fit used.
    pub samples: u64,
    /// p, the finished trajectories they came from.
    pub trajectories: u64,
    best: usize,
}

impl Ranking {
    /// Scores `fits` (library order) under `prior`.
    ///
    /// # Errors
    /// A bad prior; when no abstraction could be scored, the first abstraction's error.
    pub fn new(
        fits: Vec<(String, usize, Result<Fit, SelectError>)>,
        prior: &Prior,
        samples: u64,
        trajectories: u64,
    ) -> Result<Ranking, SelectError> {
        let log_prior = prior.log_weights(fits.len())?;
        let bic: Vec<f64> = fits
            .iter()
            .map(|(_, _, f)| f.as_ref().map_or(f64::NEG_INFINITY, |f| f.bic))
            .collect();
        if bic.iter().all(|b| *b == f64::NEG_INFINITY) {
            if let Some((_, _, Err(e))) = fits.into_iter().next() {
                return Err(e);
            }
            return Err(SelectError::EmptyLibrary);
        }
        let lp = log_posterior(&bic, &log_prior)?;
        // Highest log-posterior (not posterior: exp may underflow to ties); first on ties.
        let mut best = 0;
        for (i, &x) in lp.iter().enumerate() {
            if x > lp[best] {
                best = i;
            }
        }
        let entries = fits
            .into_iter()
            .zip(lp)
            .map(|((name, features, fit), log_posterior)| RankEntry {
                name,
                features,
                fit,
                log_posterior,
                posterior: log_posterior.exp(),
            })
            .collect();
        Ok(Ranking {
            entries,
            samples,
            trajectories,
            best,
        })
    }

    /// A ranking scored elsewhere (a selection service's reply): `entries` as they were
    /// scored, `best` the library index of the choice; `None` when `best` is not an index of
    /// `entries`.
    pub fn from_parts(
        entries: Vec<RankEntry>,
        samples: u64,
        trajectories: u64,
        best: usize,
    ) -> Option<Ranking> {
        (best < entries.len()).then_some(Ranking {
            entries,
            samples,
            trajectories,
            best,
        })
    }

    /// Library index of the MAP abstraction (with a uniform prior, the highest BIC, as the
    /// seed's §4.1.2 selects).
    pub fn best(&self) -> usize {
        self.best
    }

    pub fn best_entry(&self) -> &RankEntry {
        &self.entries[self.best]
    }

    /// P(best | D): the selection's confidence (seed §4.2.2, Fig. 4.7).
    pub fn confidence(&self) -> f64 {
        self.entries[self.best].posterior
    }

    /// Posterior per abstraction, library order.
    pub fn posterior(&self) -> Vec<f64> {
        self.entries.iter().map(|e| e.posterior).collect()
    }

    /// Library indices from most to least probable (ties by BIC, then library order).
    pub fn order(&self) -> Vec<usize> {
        let mut idx: Vec<usize> = (0..self.entries.len()).collect();
        idx.sort_by(|&a, &b| {
            let (ea, eb) = (&self.entries[a], &self.entries[b]);
            eb.log_posterior
                .total_cmp(&ea.log_posterior)
                .then(eb.bic().total_cmp(&ea.bic()))
                .then(a.cmp(&b))
        });
        idx
    }

    /// The entry of abstraction `name`.
    pub fn get(&self, name: &str) -> Option<&RankEntry> {
        self.entries.iter().find(|e| e.name == name)
    }
}

/// A ranking with its choice and the chosen abstraction's initial value function.
#[derive(Debug, Clone, PartialEq)]
pub struct Selection {
    pub ranking: Ranking,
    /// Library index of the chosen abstraction.
    pub chosen: usize,
    /// Its posterior probability.
    pub confidence: f64,
    /// Its fitted w, as V over its selection basis.
    pub initial: InitialValue,
}

impl Selection {
    /// Name of the chosen abstraction.
    pub fn name(&self) -> &str {
        &self.ranking.entries[self.chosen].name
    }
}
