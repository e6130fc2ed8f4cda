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

use skillbus_bus::env::RemoteEnv;
use skillbus_bus::{Bus, BusError, EnvError, KeyError, Name};

pub use chaining::{CHAINING_HEADER, ChainingRun};
pub use flat::{FLAT_HEADER, FlatRun};
pub use playroom::{PLAYROOM_HEADER, PlayroomRun, SelectionWhere};
pub use random::{RANDOM_HEADER, RandomEpisode, RandomRun};
pub use redroom::{REDROOM_HEADER, RedRoomEpisode, RedRoomReport, RedRoomRun, SkillSource};

/// Which environment to drive and how patient to be with it.
#[derive(Debug, Clone, PartialEq)]
pub struct Remote {
    /// The environment's name on the bus.
    pub env: String,
    /// How long to wait for the environment to appear.
    pub wait: Duration,
    /// How long a step may go without reply before it is an error.
    pub timeout: Duration,
}

impl Remote {
    /// Connects to the environment (waiting for it up to `wait`).
    pub fn connect(&self, bus: &Bus) -> Result<RemoteEnv, AgentError> {
        let name = Name::new("env", self.env.clone())?;
        RemoteEnv::connect(bus, &name, self.wait, self.timeout)
            .map_err(|source| AgentError::Connect { name, source })
    }
}

/// One finished episode, as an agent reports it.
#[derive(Debug)]
pub struct Done<'a, R> {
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

/// Steps per second of `steps` taken since `start`.
fn rate(steps: u64, start: std::time::Instant) -> f64 {
    steps as f64 / start.elapsed().as_secs_f64().max(1e-9)
}
