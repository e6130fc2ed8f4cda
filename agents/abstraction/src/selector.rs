//! Abstraction selection over a library (seed §4.1.2): Fig. 4.2 run simultaneously for every
//! abstraction while samples arrive, and the BIC of each computed in one step when a
//! selection decision is required.
//!
//! Samples arrive one at a time ([`Selector::observe`], [`Selector::observe_transition`]) or
//! as whole trajectories ([`Selector::observe_trajectory`]); each trajectory's statistics are
//! kept apart until it ends and are then added to the sums (§4.1.2). Rankings use finished
//! trajectories only: the returns of an unfinished one are not known yet.

use skillbus_wire::msg::{Abstraction, Trajectory, Transition};

use crate::config::{SampleCount, SelectorConfig};
use crate::error::SelectError;
use crate::fit::{Fit, fit};
use crate::initial::InitialValue;
use crate::posterior::Prior;
use crate::ranking::{Ranking, Selection};
use crate::sample::Sample;
use crate::statistics::Statistics;
use crate::tracker::Tracker;

/// Incremental selection over an abstraction library.
#[derive(Debug, Clone)]
pub struct Selector {
    config: SelectorConfig,
    prior: Prior,
    state_dim: usize,
    num_actions: usize,
    trackers: Vec<Tracker>,
}

impl Selector {
    /// A selector over `library` for states of `state_dim` variables and `num_actions`
    /// primitive actions, with a uniform prior.
    ///
    /// # Errors
    /// An empty library, a repeated name, an abstraction that does not fit the state or the
    /// actions (or whose basis is too large), or a bad configuration.
    pub fn new(
        library: &[Abstraction],
        state_dim: usize,
        num_actions: usize,
        config: SelectorConfig,
    ) -> Result<Selector, SelectError> {
        config.validate()?;
        if library.is_empty() {
            return Err(SelectError::EmptyLibrary);
        }
        for (i, a) in library.iter().enumerate() {
            if library[..i].iter().any(|b| b.name == a.name) {
                return Err(SelectError::DuplicateAbstraction {
                    name: a.name.clone(),
                });
            }
        }
        let trackers = library
            .iter()
            .map(|a| {
                Tracker::new(
                    a,
                    state_dim,
                    num_actions,
                    config.gamma,
                    config.selection_order,
                    config.seed,
                )
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Selector {
            config,
            prior: Prior::Uniform,
            state_dim,
            num_actions,
            trackers,
        })
    }

    /// Replaces the prior over abstractions (library order).
    ///
    /// # Errors
    /// [`SelectError::Prior`] for a prior that does not fit the library.
    pub fn with_prior(mut self, prior: Prior) -> Result<Selector, SelectError> {
        prior.log_weights(self.trackers.len())?;
        self.prior = prior;
        Ok(self)
    }

    pub fn config(&self) -> &SelectorConfig {
        &self.config
    }

    /// Scores later rankings with sample size `count` (the statistics do not depend on it, so
    /// one selector can compare the counts on the same data).
    pub fn set_sample_count(&mut self, count: SampleCount) {
        self.config.sample_count = count;
    }

    pub fn prior(&self) -> &Prior {
        &self.prior
    }

    /// Number of abstractions.
    pub fn len(&self) -> usize {
        self.trackers.len()
    }

    /// Always false (an empty library is refused).
    pub fn is_empty(&self) -> bool {
        self.trackers.is_empty()
    }

    /// Abstraction names, library order.
    pub fn names(&self) -> Vec<&str> {
        self.trackers.iter().map(Tracker::name).collect()
    }

    /// Library index of `name`.
    ///
    /// # Errors
    /// [`SelectError::UnknownAbstraction`].
    pub fn index(&self, name: &str) -> Result<usize, SelectError> {
        self.trackers
            .iter()
            .position(|t| t.name() == name)
            .ok_or_else(|| SelectError::UnknownAbstraction {
                name: name.to_owned(),
                known: self.names().iter().map(|s| (*s).to_owned()).collect(),
            })
    }

    /// Finished trajectories (p).
    pub fn trajectories(&self) -> u64 {
        self.trackers[0].totals().trajectories()
    }

    /// Samples in finished trajectories (m).
    pub fn samples(&self) -> u64 {
        self.trackers[0].totals().samples()
    }

    /// Samples of the trajectory in progress.
    pub fn open_samples(&self) -> u64 {
        self.trackers[0].open_samples()
    }

    /// Adds one sample to every abstraction (Fig. 4.2 lines 7–14); ends the trajectory after
    /// it when `sample.end`.
    ///
    /// # Errors
    /// A sample that fails [`Sample::check`]; nothing is changed then.
    pub fn observe(&mut self, sample: &Sample<'_>) -> Result<(), SelectError> {
        let at = format!("sample {} of the open trajectory", self.open_samples());
        sample.check(self.state_dim, self.num_actions, &at)?;
        self.push_checked(sample)
    }

    fn push_checked(&mut self, sample: &Sample<'_>) -> Result<(), SelectError> {
        let rho = sample.rho.unwrap_or(self.config.rho);
        for t in &mut self.trackers {
            t.push(sample.state, sample.reward, rho)?;
        }
        if sample.end {
            self.end_trajectory();
        }
        Ok(())
    }

    /// Ends the trajectory in progress: its statistics join the sums (a no-op when empty).
    pub fn end_trajectory(&mut self) {
        for t in &mut self.trackers {
            t.end_trajectory();
        }
    }

    /// Adds a bus transition (its state, action and reward); ends the trajectory when the
    /// transition ends the episode.
    ///
    /// # Errors
    /// As [`Selector::observe`].
    pub fn observe_transition(&mut self, tr: &Transition) -> Result<(), SelectError> {
        let mut s = Sample::new(&tr.state, tr.reward).with_action(&tr.action);
        s.end = tr.done();
        let at = format!("episode {} step {}", tr.episode, tr.t);
        s.check(self.state_dim, self.num_actions, &at)?;
        self.push_checked(&s)
    }

    /// Adds a whole trajectory (every step with the configured ρ) as one finished sample
    /// trajectory. A trajectory in progress from [`Selector::observe`] is ended first. The
    /// targets are the observed returns whether or not the last state is terminal (Fig. 4.2
    /// does not bootstrap), so a trajectory cut by a step cap counts as it stands.
    ///
    /// # Errors
    /// A malformed trajectory or a bad step; nothing is changed then.
    pub fn observe_trajectory(&mut self, t: &Trajectory) -> Result<(), SelectError> {
        let rho = vec![self.config.rho; t.rewards.len()];
        self.observe_trajectory_weighted(t, &rho)
    }

    /// As [`Selector::observe_trajectory`] with ρ_t given per step.
    ///
    /// # Errors
    /// As [`Selector::observe_trajectory`], or a ρ count different from the step count.
    pub fn observe_trajectory_weighted(
        &mut self,
        t: &Trajectory,
        rho: &[f64],
    ) -> Result<(), SelectError> {
        t.validate().map_err(|source| SelectError::Trajectory {
            id: t.id.clone(),
            source,
        })?;
        if rho.len() != t.rewards.len() {
            return Err(SelectError::Dimension {
                what: format!("rho of trajectory {:?}", t.id),
                got: rho.len(),
                expected: t.rewards.len(),
            });
        }
        let n = t.rewards.len();
        let samples: Vec<Sample<'_>> = (0..n)
            .map(|k| Sample {
                state: &t.states[k],
                action: Some(&t.actions[k]),
                reward: t.rewards[k],
                rho: Some(rho[k]),
                end: k + 1 == n,
            })
            .collect();
        for (k, s) in samples.iter().enumerate() {
            s.check(
                self.state_dim,
                self.num_actions,
                &format!("step {k} of trajectory {:?}", t.id),
            )?;
        }
        self.end_trajectory();
        for s in &samples {
            self.push_checked(s)?;
        }
        Ok(())
    }

    /// The summed statistics of abstraction `name`.
    ///
    /// # Errors
    /// [`SelectError::UnknownAbstraction`].
    pub fn statistics(&self, name: &str) -> Result<&Statistics, SelectError> {
        Ok(self.trackers[self.index(name)?].totals())
    }

    /// The open trajectory's statistics of abstraction `name`.
    ///
    /// # Errors
    /// [`SelectError::UnknownAbstraction`].
    pub fn open_statistics(
        &self,
        name: &str,
    ) -> Result<&crate::trajectory::TrajectoryStats, SelectError> {
        Ok(self.trackers[self.index(name)?].open())
    }

    /// Fig. 4.2 lines 15–21 for abstraction `name`.
    ///
    /// # Errors
    /// Unknown name, no finished samples, or a singular system.
    pub fn fit(&self, name: &str) -> Result<Fit, SelectError> {
        let t = &self.trackers[self.index(name)?];
        fit(
            t.totals(),
            self.config.eta,
            self.config.sample_count,
            t.name(),
        )
    }

    /// BIC and posterior of every abstraction.
    ///
    /// # Errors
    /// No finished samples; when no abstraction can be scored, the first one's error.
    pub fn rank(&self) -> Result<Ranking, SelectError> {
        if self.samples() == 0 {
            return Err(SelectError::EmptyData(
                "no finished trajectory with samples (end the trajectory first)",
            ));
        }
        let fits = self
            .trackers
            .iter()
            .map(|t| {
                (
                    t.name().to_owned(),
                    t.features(),
                    fit(
                        t.totals(),
                        self.config.eta,
                        self.config.sample_count,
                        t.name(),
                    ),
                )
            })
            .collect();
        Ranking::new(fits, &self.prior, self.samples(), self.trajectories())
    }

    /// The ranking, the MAP abstraction and its initial value function.
    ///
    /// # Errors
    /// As [`Selector::rank`].
    pub fn select(&self) -> Result<Selection, SelectError> {
        let ranking = self.rank()?;
        let chosen = ranking.best();
        let initial = self.initial_from(chosen, &ranking)?;
        Ok(Selection {
            confidence: ranking.confidence(),
            chosen,
            initial,
            ranking,
        })
    }

    /// The fitted V of abstraction `name` (see [`InitialValue`]).
    ///
    /// # Errors
    /// As [`Selector::fit`].
    pub fn initial_value(&self, name: &str) -> Result<InitialValue, SelectError> {
        let i = self.index(name)?;
        let f = self.fit(name)?;
        Ok(self.value_of(i, f.weights))
    }

    fn initial_from(&self, i: usize, ranking: &Ranking) -> Result<InitialValue, SelectError> {
        match &ranking.entries[i].fit {
            Ok(f) => Ok(self.value_of(i, f.weights.clone())),
            Err(e) => Err(e.clone()),
        }
    }

    fn value_of(&self, i: usize, weights: Vec<f64>) -> InitialValue {
        let t = &self.trackers[i];
        InitialValue {
            abstraction: t.name().to_owned(),
            fourier: t.spec(),
            inputs: t.map().inputs(),
            weights,
        }
    }
}
