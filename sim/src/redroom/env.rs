//! The Red Room as a [`skillbus_wire::Env`]: options, spec, resets from the start region, and
//! the step (check the action, actuation noise, physics, the objects' rules, perception).

use nalgebra::{Vector2, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use skillbus_wire::msg::{
    Action, ActionSpace, EnvSpec, Geometry, Observation, Polygon, Transition, VarSpec,
};
use skillbus_wire::{Env, EnvError};

use crate::episode::EpisodeClock;

use super::layout::{FeatureGeom, Layout, abstraction_library, features, variables};
use super::perception::{SensorNoise, Sighting, gaussian, observe};
use super::robot::RobotModel;
use super::room::Room;
use super::rules::{Outcome, actuate, actuating, in_height, solved};
use super::world::{Pose, World};

/// Noise on the robot's sensors and actuators. [`Default`] is non-zero, so runs differ as on a
/// robot; with a reset seed an episode is still deterministic.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Noise {
    pub sensor: SensorNoise,
    /// Relative standard deviation of each wheel's achieved speed.
    pub wheel: f64,
    /// Standard deviation of the endpoint's achieved velocity per axis, m/s.
    pub endpoint: f64,
}

impl Default for Noise {
    fn default() -> Noise {
        Noise {
            sensor: SensorNoise {
                distance: 0.005,
                angle: 0.005,
            },
            wheel: 0.02,
            endpoint: 0.002,
        }
    }
}

impl Noise {
    /// No noise at all (for tests of the physics and the rules).
    pub fn none() -> Noise {
        Noise {
            sensor: SensorNoise {
                distance: 0.0,
                angle: 0.0,
            },
            wheel: 0.0,
            endpoint: 0.0,
        }
    }

    /// Every standard deviation multiplied by `k`.
    pub fn scaled(self, k: f64) -> Noise {
        Noise {
            sensor: SensorNoise {
                distance: self.sensor.distance * k,
                angle: self.sensor.angle * k,
            },
            wheel: self.wheel * k,
            endpoint: self.endpoint * k,
        }
    }
}

/// How a [`RedRoom`] runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RedRoomOptions {
    /// Seed of the start RNG used by resets without a seed of their own.
    pub seed: u64,
    /// Control rate, Hz (one step per control period).
    pub hz: f64,
    /// Physics substeps per control step.
    pub substeps: u32,
    pub noise: Noise,
    /// Episode step cap (default: 30 simulated minutes at 10 Hz).
    pub max_steps: Option<u64>,
    pub robot: RobotModel,
}

impl Default for RedRoomOptions {
    fn default() -> RedRoomOptions {
        RedRoomOptions {
            seed: 0,
            hz: 10.0,
            substeps: 2,
            noise: Noise::default(),
            max_steps: Some(18_000),
            robot: RobotModel::default(),
        }
    }
}

/// The Red Room (seed §6.1.2): a room of walls, doors and typed objects, and a
/// differential-drive robot with one arm endpoint.
///
/// Actions are continuous, `[left wheel, right wheel, endpoint dx, dy, dz]`: wheel speeds in
/// m/s within ±`wheel_speed`, and the endpoint's velocity in the torso's frame (forward, left,
/// up) in m/s within ±`endpoint_speed`; anything else is refused and nothing is applied. Each
/// step lasts `1/hz` seconds and earns −`1/hz` (−1 per second). The state is
/// [`super::layout`]'s. Pressing a goal object ends the episode (`terminal`).
#[derive(Debug)]
pub struct RedRoom {
    room: Room,
    options: RedRoomOptions,
    spec: EnvSpec,
    layout: Layout,
    features: Vec<FeatureGeom>,
    rng: ChaCha8Rng,
    /// Noise of the current episode (seeded by the reset).
    episode_rng: ChaCha8Rng,
    world: World,
    bits: Vec<bool>,
    /// An object may actuate again only after the endpoint has left its contact region.
    armed: Vec<bool>,
    held: Vec<Sighting>,
    visible: Vec<bool>,
    clock: EpisodeClock,
    /// What the last step changed: (object, its new bit).
    last_changes: Vec<(usize, bool)>,
}

impl RedRoom {
    /// A Red Room in `room`; call [`Env::reset`] before stepping.
    pub fn new(room: Room, options: RedRoomOptions) -> RedRoom {
        let layout = Layout::of(&room);
        let features = features(&room);
        let pose = Pose {
            position: (room.start.min + room.start.max) / 2.0,
            heading: room.start.heading.0,
        };
        let world = World::new(
            &room,
            options.robot,
            pose,
            1.0 / options.hz,
            options.substeps,
        );
        RedRoom {
            spec: spec(&room, &options, &features),
            bits: initial_bits(&room),
            armed: vec![true; room.objects.len()],
            held: vec![[0.0; 6]; features.len()],
            visible: vec![false; features.len()],
            rng: ChaCha8Rng::seed_from_u64(options.seed),
            episode_rng: ChaCha8Rng::seed_from_u64(options.seed),
            clock: EpisodeClock::new(options.max_steps),
            last_changes: vec![],
            world,
            layout,
            features,
            room,
            options,
        }
    }

    pub fn room(&self) -> &Room {
        &self.room
    }

    pub fn options(&self) -> &RedRoomOptions {
        &self.options
    }

    pub fn layout(&self) -> Layout {
        self.layout
    }

    pub fn features(&self) -> &[FeatureGeom] {
        &self.features
    }

    /// The physics (pose, endpoint, doors).
    pub fn world(&self) -> &World {
        &self.world
    }

    /// The room's bits: one per object, then one per door (open).
    pub fn bits(&self) -> &[bool] {
        &self.bits
    }

    /// Objects whose bit the last step changed, with the new value.
    pub fn last_changes(&self) -> &[(usize, bool)] {
        &self.last_changes
    }

    /// Simulated seconds since the reset.
    pub fn time(&self) -> f64 {
        self.clock.t() as f64 / self.options.hz
    }

    /// Starts an episode with the robot at `pose` (for tests and demonstrations); `seed` seeds
    /// the episode's noise.
    pub fn reset_to(&mut self, pose: Pose, seed: u64) -> Observation {
        let episode = self.clock.begin();
        self.episode_rng = ChaCha8Rng::seed_from_u64(seed ^ 0x0005_EED0_F4ED_400D_u64);
        self.world = World::new(
            &self.room,
            self.options.robot,
            pose,
            1.0 / self.options.hz,
            self.options.substeps,
        );
        self.bits = initial_bits(&self.room);
        self.armed = vec![true; self.room.objects.len()];
        self.held = vec![[0.0; 6]; self.features.len()];
        self.last_changes.clear();
        self.visible = observe(
            &self.world,
            &self.features,
            &mut self.held,
            self.options.noise.sensor,
            &mut self.episode_rng,
        );
        Observation {
            episode,
            state: self.state(),
        }
    }

    /// The current state vector (layout in [`super::layout`]).
    pub fn state(&self) -> Vec<f64> {
        let pose = self.world.pose();
        let (l, r) = self.world.wheels();
        let e = self.world.endpoint();
        let mut s = Vec::with_capacity(self.layout.dim());
        s.extend([
            pose.position.x,
            pose.position.y,
            pose.heading,
            l,
            r,
            e.x,
            e.y,
            e.z,
        ]);
        s.extend(self.bits.iter().map(|&b| f64::from(u8::from(b))));
        for (h, &v) in self.held.iter().zip(&self.visible) {
            s.push(f64::from(u8::from(v)));
            s.extend_from_slice(h);
        }
        s
    }

    /// Checks an action against the bounds; the components on success.
    fn parse(&self, action: &Action) -> Result<[f64; 5], EnvError> {
        self.spec
            .actions
            .check(action)
            .map_err(EnvError::InvalidAction)?;
        let (Action::Continuous(v), ActionSpace::Continuous { dims }) =
            (action, &self.spec.actions)
        else {
            return Err(EnvError::InvalidAction(
                "the Red Room takes continuous actions".into(),
            ));
        };
        for (x, d) in v.iter().zip(dims) {
            if *x < d.low || *x > d.high {
                return Err(EnvError::InvalidAction(format!(
                    "{} = {x} is outside [{}, {}]",
                    d.name, d.low, d.high
                )));
            }
        }
        Ok([v[0], v[1], v[2], v[3], v[4]])
    }
}

fn initial_bits(room: &Room) -> Vec<bool> {
    let mut bits = vec![false; room.objects.len() + room.doors.len()];
    for (d, door) in room.doors.iter().enumerate() {
        bits[room.door_bit(d)] = door.open;
    }
    bits
}

fn spec(room: &Room, options: &RedRoomOptions, features: &[FeatureGeom]) -> EnvSpec {
    let m = &options.robot;
    let dim = |name: &str, bound: f64| VarSpec {
        name: name.to_owned(),
        low: -bound,
        high: bound,
    };
    EnvSpec {
        envs: 1,
        kind: "redroom".to_owned(),
        variables: variables(room, m),
        actions: ActionSpace::Continuous {
            dims: vec![
                dim("wheel.left", m.wheel_speed),
                dim("wheel.right", m.wheel_speed),
                dim("endpoint.dx", m.endpoint_speed),
                dim("endpoint.dy", m.endpoint_speed),
                dim("endpoint.dz", m.endpoint_speed),
            ],
        },
        abstractions: abstraction_library(room, m),
        geometry: Some(geometry(room, features)),
        max_steps: options.max_steps,
        dt: Some(1.0 / options.hz),
    }
}

/// The room for drawing and for controllers: wall pieces and closed door leaves as polygons,
/// the room's bounds and its features.
pub fn geometry(room: &Room, features: &[FeatureGeom]) -> Geometry {
    let rect = |a: Vector2<f64>, b: Vector2<f64>, thickness: f64| {
        let d = (b - a).normalize();
        let n = Vector2::new(-d.y, d.x) * (thickness / 2.0);
        Polygon {
            points: [a - n, b - n, b + n, a + n]
                .iter()
                .map(|p| [p.x, p.y])
                .collect(),
        }
    };
    let mut polygons = Vec::new();
    for (wi, w) in room.walls.iter().enumerate() {
        let mut cuts: Vec<(f64, f64)> = room
            .doors
            .iter()
            .filter(|d| d.wall == wi)
            .map(|d| d.gap)
            .collect();
        cuts.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut at = 0.0;
        for (g0, g1) in cuts.into_iter().chain([(w.length(), w.length())]) {
            if g0 - at > 1e-9 {
                polygons.push(rect(w.point(at), w.point(g0), w.thickness));
            }
            at = g1;
        }
    }
    for d in &room.doors {
        let tip =
            d.hinge + Vector2::new(libm::cos(d.closed_angle), libm::sin(d.closed_angle)) * d.length;
        polygons.push(rect(d.hinge, tip, room.walls[d.wall].thickness * 0.8));
    }
    Geometry {
        polygons,
        circles: vec![],
        bounds: Some(room.bounds()),
        features: features.iter().map(FeatureGeom::to_wire).collect(),
    }
}

impl Env for RedRoom {
    fn spec(&self) -> &EnvSpec {
        &self.spec
    }

    fn reset(&mut self, seed: Option<u64>) -> Result<Observation, EnvError> {
        let seed = seed.unwrap_or_else(|| self.rng.random());
        let mut starts = ChaCha8Rng::seed_from_u64(seed);
        let s = self.room.start;
        let pose = Pose {
            position: Vector2::new(
                starts.random_range(s.min.x..=s.max.x),
                starts.random_range(s.min.y..=s.max.y),
            ),
            heading: starts.random_range(s.heading.0..=s.heading.1),
        };
        Ok(self.reset_to(pose, seed))
    }

    fn step(&mut self, action: &Action) -> Result<Transition, EnvError> {
        let [l, r, dx, dy, dz] = self.parse(action)?;
        let episode = self.clock.running()?;
        let state = self.state();
        let noise = self.options.noise;
        let rng = &mut self.episode_rng;
        let wheels = (
            l * (1.0 + noise.wheel * gaussian(rng)),
            r * (1.0 + noise.wheel * gaussian(rng)),
        );
        let velocity = Vector3::new(dx, dy, dz)
            + Vector3::new(gaussian(rng), gaussian(rng), gaussian(rng)) * noise.endpoint;
        let doors: Vec<bool> = (0..self.room.doors.len())
            .map(|d| self.bits[self.room.door_bit(d)])
            .collect();
        let dt = 1.0 / self.options.hz;
        let motion = self.world.step(dt, wheels, velocity, &doors);

        // The objects' rules: an actuating touch of an armed object.
        self.last_changes.clear();
        let touching = self.world.touching();
        let z = self.world.endpoint_in_room().z;
        for o in 0..self.room.objects.len() {
            let object = &self.room.objects[o];
            let inside = touching.contains(&o) && in_height(object, z);
            if !inside {
                self.armed[o] = true;
                continue;
            }
            if self.armed[o] && actuating(object, motion.endpoint_delta, dt) {
                self.armed[o] = false;
                if let Outcome::Changed(now) = actuate(&self.room, &mut self.bits, o) {
                    self.last_changes.push((o, now));
                }
            }
        }
        self.visible = observe(
            &self.world,
            &self.features,
            &mut self.held,
            noise.sensor,
            &mut self.episode_rng,
        );
        let terminal = solved(&self.room, &self.bits);
        let (t, truncated) = self.clock.step(terminal);
        Ok(Transition {
            episode,
            t,
            state,
            action: action.clone(),
            reward: -dt,
            next_state: self.state(),
            terminal,
            truncated,
        })
    }
}
