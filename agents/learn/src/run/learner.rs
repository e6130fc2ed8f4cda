//! The learner side of the harness: what a run is given ([`RunContext`]), what it reports per
//! episode ([`EpisodeRecord`]), the [`Learner`] trait, and a named [`Condition`].

use std::fmt;

use skillbus_wire::msg::EpisodeStat;

/// Any error a learner run can fail with (`anyhow::Error` and every `std::error::Error + Send +
/// Sync` convert into it).
pub type BoxError = Box<dyn std::error::Error + Send + Sync + 'static>;

/// What one run of a learner is given.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RunContext {
    /// Run index, `0..runs`.
    pub run: usize,
    /// The run's seed, [`run_seed`](super::run_seed)`(base_seed, run)`; the only source of
    /// randomness a reproducible learner uses.
    pub seed: u64,
    /// How many episodes the run must report.
    pub episodes: usize,
}

/// One finished episode, as a learner reports it. The harness numbers episodes in the order
/// they are reported, from 0.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct EpisodeRecord {
    /// Undiscounted return. Non-finite values are kept as data (they show up as `NaN`/`inf`).
    pub ret: f64,
    /// Primitive steps taken.
    pub steps: u64,
    /// How often each option (by skill id) was invoked; primitive actions are not listed.
    pub options_used: Vec<(String, u32)>,
}

impl EpisodeRecord {
    /// An episode that used no options.
    #[must_use]
    pub fn new(ret: f64, steps: u64) -> Self {
        Self {
            ret,
            steps,
            options_used: Vec::new(),
        }
    }

    /// Adds option usage counts.
    #[must_use]
    pub fn with_options(mut self, options_used: Vec<(String, u32)>) -> Self {
        self.options_used = options_used;
        self
    }

    /// The bus message for this episode, for learners that also publish their progress on
    /// `metrics/{agent}/episodes`.
    #[must_use]
    pub fn to_stat(&self, agent: &str, run: u32, episode: u64) -> EpisodeStat {
        EpisodeStat {
            interrupted: 0,
            agent: agent.to_owned(),
            run,
            episode,
            ret: self.ret,
            steps: self.steps,
            options_used: self.options_used.clone(),
        }
    }
}

/// A learner the harness can run: runs `ctx.episodes` episodes seeded by `ctx.seed` and calls
/// `on_episode` once per finished episode, in order.
///
/// Runs are executed in parallel on shared `&self`, so a learner keeps per-run state inside
/// `run` (build the agent and the environment there) and only shares read-only configuration.
pub trait Learner: Sync {
    /// Runs one independent run.
    ///
    /// # Errors
    /// Whatever makes the run impossible (a bad configuration, a lost remote environment); the
    /// harness reports it with the condition, run index and seed.
    fn run(
        &self,
        ctx: RunContext,
        on_episode: &mut dyn FnMut(EpisodeRecord),
    ) -> Result<(), BoxError>;
}

impl<L: Learner + ?Sized> Learner for &L {
    fn run(
        &self,
        ctx: RunContext,
        on_episode: &mut dyn FnMut(EpisodeRecord),
    ) -> Result<(), BoxError> {
        (**self).run(ctx, on_episode)
    }
}

/// A [`Learner`] made from a closure; see [`Condition::from_fn`].
pub struct FnLearner<F>(pub F);

impl<F> fmt::Debug for FnLearner<F> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("FnLearner(..)")
    }
}

impl<F, E> Learner for FnLearner<F>
where
    F: Fn(RunContext, &mut dyn FnMut(EpisodeRecord)) -> Result<(), E> + Sync,
    E: Into<BoxError>,
{
    fn run(
        &self,
        ctx: RunContext,
        on_episode: &mut dyn FnMut(EpisodeRecord),
    ) -> Result<(), BoxError> {
        (self.0)(ctx, on_episode).map_err(Into::into)
    }
}

/// One experimental condition: a name (used for its CSV file and in figures) and its learner.
pub struct Condition<'a> {
    name: String,
    learner: Box<dyn Learner + 'a>,
}

impl<'a> Condition<'a> {
    /// A condition running `learner`. The name is checked by
    /// `skillbus_experiments::run_experiment`: 1-64 characters from `[A-Za-z0-9_.-]`, not
    /// starting with `.`, and not `summary`.
    pub fn new(name: impl Into<String>, learner: impl Learner + 'a) -> Self {
        Self {
            name: name.into(),
            learner: Box::new(learner),
        }
    }

    /// A condition running a closure `f(ctx, on_episode)`.
    pub fn from_fn<F, E>(name: impl Into<String>, f: F) -> Self
    where
        F: Fn(RunContext, &mut dyn FnMut(EpisodeRecord)) -> Result<(), E> + Sync + 'a,
        E: Into<BoxError> + 'a,
    {
        Self::new(name, FnLearner(f))
    }

    /// The condition's name.
    #[must_use]
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The condition's learner.
    #[must_use]
    pub fn learner(&self) -> &(dyn Learner + 'a) {
        self.learner.as_ref()
    }
}

impl fmt::Debug for Condition<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Condition")
            .field("name", &self.name)
            .finish_non_exhaustive()
    }
}
