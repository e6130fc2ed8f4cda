//! The Continuous Playroom as a [`skillbus_wire::Env`]: options, spec, episodes and drawing.

use crate::episode::EpisodeClock;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use skillbus_wire::msg::{
    Action, ActionSpace, EnvSpec, Geometry, Observation, Transition, VarSpec,
};
use skillbus_wire::{Env, EnvError};

use super::features::abstraction_library;
use super::layout::{fallback_objects, random_room};
use super::rules::{Event, PlayAction, apply};
use super::state::{Effector, Object, Room, STATE_DIM, variable_names};
use super::targets::OBJECT_RADIUS;

/// Radius effectors are drawn with (they are points to the rules).
pub const EFFECTOR_DRAW_RADIUS: f64 = 0.02;

/// How a [`Playroom`] runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct PlayroomOptions {
    /// Seed of the layout RNG used by resets without a seed of their own.
    pub seed: u64,
    /// Episode step cap: the step that reaches it is `truncated` (0 behaves like 1).
    pub max_steps: Option<u64>,
}

/// The Continuous Playroom (seed §4.2).
///
/// State: the 20 variables of [`super::state`]; actions: the 13 of [`super::rules`]; reward −1
/// per step and 100 000 when the monkey squeaks, which ends the episode (`terminal`). Each reset
/// draws a new layout ([`super::layout`]); `reset(Some(seed))` draws it from `seed` alone, so
/// the same seed gives the same room, and `reset(None)` draws from the environment's RNG, seeded
/// by [`PlayroomOptions::seed`] (so the first `reset(None)` equals `reset(Some(options.seed))`). The spec carries the 17-abstraction library
/// ([`super::features`]) and an empty [`Geometry`]: the layout changes every episode and lives in
/// the state, so draw a state with [`geometry_of`].
#[derive(Debug, Clone)]
pub struct Playroom {
    options: PlayroomOptions,
    spec: EnvSpec,
    rng: ChaCha8Rng,
    room: Room,
    clock: EpisodeClock,
    last_event: Option<Event>,
}

impl Playroom {
    /// A Playroom; call [`Env::reset`] before stepping.
    pub fn new(options: PlayroomOptions) -> Self {
        // A placeholder until the first reset (stepping before it is refused).
        let room = Room {
            effectors: [[0.5; 2]; 3],
            objects: fallback_objects(),
            light: false,
            music: false,
        };
        Playroom {
            spec: spec(&options),
            rng: ChaCha8Rng::seed_from_u64(options.seed),
            room,
            clock: EpisodeClock::new(options.max_steps),
            last_event: None,
            options,
        }
    }

    pub fn options(&self) -> &PlayroomOptions {
        &self.options
    }

    /// The current room.
    pub fn room(&self) -> &Room {
        &self.room
    }

    /// The current state vector.
    pub fn state(&self) -> [f64; STATE_DIM] {
        self.room.to_state()
    }

    /// Steps taken in the current episode.
    pub fn t(&self) -> u64 {
        self.clock.t()
    }

    /// What the last step did (`None` right after a reset).
    pub fn last_event(&self) -> Option<Event> {
        self.last_event
    }

    /// The current room, for drawing.
    pub fn geometry(&self) -> Geometry {
        geometry_of(&self.room)
    }

    /// Starts a new episode in a given room (for tests and demonstrations), used as given.
    pub fn reset_to(&mut self, room: Room) -> Observation {
        let episode = self.clock.begin();
        self.last_event = None;
        self.room = room;
        Observation {
            episode,
            state: room.to_state().to_vec(),
        }
    }
}

/// The circles of a room: one per object (radius [`OBJECT_RADIUS`]) and one per effector
/// (radius [`EFFECTOR_DRAW_RADIUS`]), named after them.
pub fn geometry_of(room: &Room) -> Geometry {
    let objects = Object::ALL
        .into_iter()
        .map(|o| (o.name().to_owned(), room.object(o), OBJECT_RADIUS));
    let effectors = Effector::ALL
        .into_iter()
        .map(|e| (e.name().to_owned(), room.effector(e), EFFECTOR_DRAW_RADIUS));
    Geometry {
        polygons: vec![],
        circles: objects.chain(effectors).collect(),
        ..Geometry::default()
    }
}

fn spec(options: &PlayroomOptions) -> EnvSpec {
    EnvSpec {
        envs: 1,
        kind: "playroom".to_owned(),
        variables: variable_names()
            .into_iter()
            .map(|name| VarSpec {
                name,
                low: 0.0,
                high: 1.0,
            })
            .collect(),
        actions: ActionSpace::Discrete {
            names: PlayAction::names(),
        },
        abstractions: abstraction_library(),
        geometry: Some(Geometry::default()),
        max_steps: options.max_steps,
        dt: None,
    }
}

impl Env for Playroom {
    fn spec(&self) -> &EnvSpec {
        &self.spec
    }

    fn reset(&mut self, seed: Option<u64>) -> Result<Observation, EnvError> {
        let room = match seed {
            Some(s) => random_room(&mut ChaCha8Rng::seed_from_u64(s)),
            None => random_room(&mut self.rng),
        };
        Ok(self.reset_to(room))
    }

    fn step(&mut self, action: &Action) -> Result<Transition, EnvError> {
        self.spec
            .actions
            .check(action)
            .map_err(EnvError::InvalidAction)?;
        let Some(play) = (match action {
            Action::Discrete(a) => PlayAction::from_index(*a),
            Action::Continuous(_) => None,
        }) else {
            return Err(EnvError::InvalidAction(format!(
                "{action:?} is not a Playroom action"
            )));
        };
        let episode = self.clock.running()?;
        let state = self.room.to_state();
        let event = apply(&mut self.room, play);
        self.last_event = Some(event);
        let terminal = event.terminal();
        let (t, truncated) = self.clock.step(terminal);
        Ok(Transition {
            episode,
            t,
            state: state.to_vec(),
            action: action.clone(),
            reward: event.reward(),
            next_state: self.room.to_state().to_vec(),
            terminal,
            truncated,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spec_declares_twenty_variables_thirteen_actions_seventeen_abstractions() {
        let p = Playroom::new(PlayroomOptions {
            seed: 0,
            max_steps: Some(9),
        });
        let s = p.spec();
        assert_eq!(s.kind, "playroom");
        assert_eq!(s.variables.len(), STATE_DIM);
        assert!(s.variables.iter().all(|v| (v.low, v.high) == (0.0, 1.0)));
        assert_eq!(s.variables[16].name, "light");
        let ActionSpace::Discrete { names } = &s.actions else {
            panic!("discrete actions expected");
        };
        assert_eq!(names.len(), 13);
        assert_eq!(s.abstractions.len(), 17);
        assert_eq!(s.max_steps, Some(9));
    }

    #[test]
    fn errors_before_reset_after_the_end_and_for_bad_actions() {
        let mut p = Playroom::new(PlayroomOptions::default());
        assert!(matches!(
            p.step(&Action::Discrete(0)),
            Err(EnvError::NotReset)
        ));
        p.reset(Some(1)).unwrap();
        for bad in [Action::Discrete(13), Action::Continuous(vec![0.0])] {
            assert!(matches!(p.step(&bad), Err(EnvError::InvalidAction(_))));
        }
        let mut capped = Playroom::new(PlayroomOptions {
            seed: 0,
            max_steps: Some(2),
        });
        capped.reset(None).unwrap();
        assert!(!capped.step(&Action::Discrete(0)).unwrap().done());
        let last = capped.step(&Action::Discrete(0)).unwrap();
        assert!(last.truncated && !last.terminal);
        assert!(matches!(
            capped.step(&Action::Discrete(0)),
            Err(EnvError::EpisodeOver { episode: 0, t: 2 })
        ));
    }

    #[test]
    fn geometry_draws_six_objects_and_three_effectors() {
        let mut p = Playroom::new(PlayroomOptions::default());
        p.reset(Some(4)).unwrap();
        let g = p.geometry();
        assert_eq!(g.circles.len(), 9);
        assert_eq!(g.circles[0].0, "red_button");
        assert_eq!(g.circles[0].1, p.room().object(Object::RedButton));
        assert_eq!(g.circles[8].0, "hand");
        assert_eq!(g.circles[8].2, EFFECTOR_DRAW_RADIUS);
    }
}
