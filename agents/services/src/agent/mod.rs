//! The agents of `skillbus agent …` on the bus: each drives a remote environment episode by
//! episode, publishes every episode on `metrics/{agent}/episodes`, and reports it to its caller
//! (which prints it). Random actions, the flat learner, skill chaining (announcing converged
//! skills on `skills/{id}`), the Playroom agent (selection local or in the service) and the Red
//! Room robot (its task planner, skills acquired with the CST service into the library).

mod chaining;
mod flat;
mod playroom;
mod random;
mod redroom;

use std::time::Duration;

use skillbus_bus::env::{RemoteEnv, VecEnv};
use skillbus_bus::{Bus, BusError, EnvError, KeyError, Name};

pub use chaining::{CHAINING_HEADER, ChainingRun};
pub use flat::{FLAT_HEADER, FlatRun};
pub use playroom::{PLAYROOM_HEADER, PlayroomRun, SelectionWhere};
pub use random::{RANDOM_HEADER, RandomEpisode, RandomRun};
pub use redroom::{REDROOM_HEADER, RedRoomEpisode, RedRoomReport, RedRoomRun, SkillSource};
pub use skillbus_learn::run::run_seed;

/// Which environment to drive and how patient to be with it.
#[derive(Debug, Clone, PartialEq)]
pub struct Remote {
    /// The environment's name on the bus.
    pub env: String,
    /// How long to wait for the environment to appear.
    pub wait: Duration,
    /// How long a step may go without reply before it is an error.
    pub timeout: Duration,
    /// The slot to drive when the simulator serves several (`sim … --envs N`); the first of
    /// [`Remote::connect_runs`]'s.
    pub slot: Option<u32>,
    /// How long an episode may keep failing because the simulator is unreachable (timeouts,
    /// nothing answering, a restarted simulator that lost the episode) before the agent gives
    /// up; meanwhile it retries with backoff and starts the episode afresh ([`Remote::attempt`]).
    /// Zero: the first such failure is fatal.
    pub retry_for: Duration,
}

impl Remote {
    /// Connects to the environment (waiting for it up to `wait`): its slot `slot` when given.
    pub fn connect(&self, bus: &Bus) -> Result<RemoteEnv, AgentError> {
        match self.slot {
            None => {
                let name = Name::new("env", self.env.clone())?;
                RemoteEnv::connect(bus, &name, self.wait, self.timeout)
                    .map_err(|source| AgentError::Connect { name, source })
            }
            Some(_) => Ok(self.connect_runs(bus, 1)?.remove(0)),
        }
    }

    /// `runs` consecutive slots of a vector environment from `slot` (default 0), one per run:
    /// runs stepping at once share batches ([`VecEnv::into_slots`]).
    pub fn connect_runs(&self, bus: &Bus, runs: u32) -> Result<Vec<RemoteEnv>, AgentError> {
        let name = Name::new("env", self.env.clone())?;
        let first = self.slot.unwrap_or(0);
        let range = first..first.saturating_add(runs);
        VecEnv::connect_range(bus, &name, Some(range), self.wait, self.timeout)
            .and_then(VecEnv::into_slots)
            .map_err(|source| AgentError::Connect { name, source })
    }
}

impl Remote {
    /// Runs `episode` until it completes: while it fails because the simulator is lost, waits
    /// (0.25 s, doubling to 5 s) and runs it again from the start, for up to `retry_for` from the
    /// first failure. Returns its value and how many attempts were cut short.
    pub fn attempt<T>(
        &self,
        what: &str,
        mut episode: impl FnMut() -> Result<T, AgentError>,
    ) -> Result<(T, u32), AgentError> {
        let (mut interrupted, mut backoff) = (0u32, Duration::from_millis(250));
        let mut since = None;
        loop {
            match episode() {
                Ok(v) => {
                    if interrupted > 0 {
                        tracing::info!(
                            "{what}: the simulator is back after {interrupted} failed attempts"
                        );
                    }
                    return Ok((v, interrupted));
                }
                Err(e) if e.lost_simulator() => {
                    let first = *since.get_or_insert_with(std::time::Instant::now);
                    if first.elapsed() >= self.retry_for {
                        return Err(AgentError::Lost {
                            what: what.to_owned(),
                            after: first.elapsed(),
                            source: Box::new(e),
                        });
                    }
                    interrupted += 1;
                    tracing::warn!(
                        "{what}: {e:#} — the simulator is unreachable; retrying in {backoff:?}"
                    );
                    std::thread::sleep(backoff);
                    backoff = (backoff * 2).min(Duration::from_secs(5));
                }
                Err(e) => return Err(e),
            }
        }
    }
}

/// Runs one learner per environment at once, run k on `envs[k]`, each on a thread of its own;
/// every run goes to its end, and the first error (by run) is returned.
fn run_all<R: Send>(
    envs: Vec<RemoteEnv>,
    on_episode: impl FnMut(&Done<'_, R>) + Send,
    run: impl Fn(u32, RemoteEnv, &mut dyn FnMut(&Done<'_, R>)) -> Result<(), AgentError> + Sync,
) -> Result<(), AgentError> {
    let report = std::sync::Mutex::new(on_episode);
    std::thread::scope(|s| {
        let handles: Vec<_> = envs
            .into_iter()
            .enumerate()
            .map(|(k, env)| {
                let (run, report) = (&run, &report);
                s.spawn(move || {
                    run(k as u32, env, &mut |d| {
                        if let Ok(mut f) = report.lock() {
                            f(d);
                        }
                    })
                })
            })
            .collect();
        handles
            .into_iter()
            .enumerate()
            .try_for_each(|(run, h)| h.join().unwrap_or(Err(AgentError::Panicked { run })))
    })
}

/// One finished episode, as an agent reports it.
#[derive(Debug)]
pub struct Done<'a, R> {
    /// The run it belongs to (0 unless the agent runs several, `--runs`).
    pub run: u32,
    /// The episode's index (0-based).
    pub episode: u64,
    /// Steps per second of the episode, physics and the bus included.
    pub steps_per_second: f64,
    /// The agent's own report of the episode.
    pub report: &'a R,
}

/// Why an agent stopped.
#[derive(Debug, thiserror::Error)]
pub enum AgentError {
    #[error("connecting to environment {name}")]
    Connect {
        name: Name,
        #[source]
        source: BusError,
    },
    #[error("the random agent needs a discrete action space")]
    NotDiscrete,
    #[error("announcing skill {id}")]
    Announce {
        id: Name,
        #[source]
        source: BusError,
    },
    #[error("the robot: {0}")]
    Robot(String),
    #[error("run {run} panicked")]
    Panicked { run: usize },
    #[error("{what}: the simulator stayed unreachable for {after:?}")]
    Lost {
        what: String,
        after: Duration,
        #[source]
        source: Box<AgentError>,
    },
    #[error("segmenting the demonstrations (is `skillbus serve cst` running?)")]
    Segment {
        #[source]
        source: BusError,
    },
    #[error("storing skill {id} in the library")]
    Store {
        id: String,
        #[source]
        source: skillbus_library::service::ClientError,
    },
    #[error("no manipulation skills for {kinds} in the library after {wait:?}")]
    NoSkills { kinds: String, wait: Duration },
    #[error(transparent)]
    Bus(#[from] BusError),
    #[error(transparent)]
    Key(#[from] KeyError),
    #[error(transparent)]
    Env(#[from] EnvError),
    #[error(transparent)]
    Flat(#[from] skillbus_learn::FlatError),
    #[error(transparent)]
    Chaining(#[from] skillbus_chaining::ChainingError),
    #[error(transparent)]
    Playroom(#[from] skillbus_playroom::PlayroomError),
}

impl AgentError {
    /// The environment's failure inside, if the error is one.
    pub fn env_error(&self) -> Option<&EnvError> {
        match self {
            AgentError::Env(e)
            | AgentError::Flat(skillbus_learn::FlatError::Env(e))
            | AgentError::Chaining(skillbus_chaining::ChainingError::Env(e)) => Some(e),
            _ => None,
        }
    }

    /// Whether the simulator is gone or lost the episode: a call timed out, nothing answers,
    /// or it refuses a step before a reset (it restarted). What a retry can mend.
    pub fn lost_simulator(&self) -> bool {
        let Some(e) = self.env_error() else {
            return false;
        };
        match skillbus_bus::env::bus_error(e) {
            Some(BusError::Timeout { .. } | BusError::NoResponder { .. }) => true,
            Some(BusError::Remote { message, .. }) => {
                message.contains(&EnvError::NotReset.to_string())
            }
            _ => false,
        }
    }
}

/// Publishes episode `episode` of run `run` with the attempts a lost simulator cut short.
fn publish(
    stats: &skillbus_bus::endpoints::Publisher<skillbus_bus::msg::EpisodeStat>,
    rec: &skillbus_learn::run::EpisodeRecord,
    (agent, run, episode): (&str, u32, u64),
    interrupted: u32,
) -> Result<(), AgentError> {
    let mut stat = rec.to_stat(agent, run, episode);
    stat.interrupted = interrupted;
    Ok(stats.put(&stat)?)
}

/// Steps per second of `steps` taken since `start`.
fn rate(steps: u64, start: std::time::Instant) -> f64 {
    steps as f64 / start.elapsed().as_secs_f64().max(1e-9)
}
