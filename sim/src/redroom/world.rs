//! The Red Room's bodies on rapier2d, and one control step split by phase: drive the base,
//! move the endpoint, swing the doors, integrate, and find what the endpoint touches.
//!
//! rapier's math types (glam's `DVec2`, `Pose2`) stay inside this file; everything it returns
//! is nalgebra or plain `f64`.

use nalgebra::{Vector2, Vector3};
use rapier2d_f64::prelude::{
    ColliderBuilder, ColliderHandle, PhysicsWorld, QueryFilter, Ray, RigidBodyBuilder,
    RigidBodyHandle,
};

type RVec = rapier2d_f64::math::Vector;
type RPose = rapier2d_f64::math::Pose;

use super::robot::RobotModel;
use super::room::Room;
use super::rules::contact_depth;

fn rv(v: Vector2<f64>) -> RVec {
    RVec::new(v.x, v.y)
}

/// The pose of the robot's base: centre and heading (radians, in (−π, π]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    pub position: Vector2<f64>,
    pub heading: f64,
}

impl Pose {
    /// Unit vector of the heading.
    pub fn forward(&self) -> Vector2<f64> {
        Vector2::new(libm::cos(self.heading), libm::sin(self.heading))
    }

    /// A point of the torso's frame (x forward, y left) in the room.
    pub fn to_room(&self, local: Vector2<f64>) -> Vector2<f64> {
        let f = self.forward();
        let left = Vector2::new(-f.y, f.x);
        self.position + f * local.x + left * local.y
    }
}

/// One swinging door leaf.
#[derive(Debug, Clone)]
struct Leaf {
    body: RigidBodyHandle,
    hinge: Vector2<f64>,
    closed: f64,
    /// Current rotation from closed, radians (0 closed, `open_angle` open).
    swing: f64,
    open_angle: f64,
    speed: f64,
}

/// The room's physics: walls, door leaves, object contact regions and the robot's base.
pub struct World {
    physics: PhysicsWorld,
    robot: RigidBodyHandle,
    leaves: Vec<Leaf>,
    /// Contact region of each object, in object order.
    contacts: Vec<ColliderHandle>,
    model: RobotModel,
    substeps: u32,
    /// Current wheel speeds (left, right), m/s.
    wheels: (f64, f64),
    /// The endpoint in the torso's frame.
    endpoint: Vector3<f64>,
}

/// What one control step moved.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Motion {
    /// The endpoint's displacement in the room (x, y) and in height, over the step.
    pub endpoint_delta: Vector3<f64>,
}

impl std::fmt::Debug for World {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("World")
            .field("pose", &self.pose())
            .field("wheels", &self.wheels)
            .field("endpoint", &self.endpoint)
            .field("leaves", &self.leaves)
            .finish_non_exhaustive()
    }
}

impl World {
    /// Builds the room with the robot at `pose` and every door as the room starts it.
    pub fn new(room: &Room, model: RobotModel, pose: Pose, dt: f64, substeps: u32) -> World {
        let mut physics = PhysicsWorld::new();
        physics.gravity = RVec::ZERO;
        let substeps = substeps.max(1);
        physics.integration_parameters.dt = dt / f64::from(substeps);

        let fixed = physics.insert_body(RigidBodyBuilder::fixed());
        for (wi, wall) in room.walls.iter().enumerate() {
            // The wall's pieces between door gaps.
            let mut gaps: Vec<(f64, f64)> = room
                .doors
                .iter()
                .filter(|d| d.wall == wi)
                .map(|d| d.gap)
                .collect();
            gaps.sort_by(|a, b| a.0.total_cmp(&b.0));
            let mut at = 0.0;
            let mut pieces = Vec::new();
            for (g0, g1) in gaps {
                pieces.push((at, g0));
                at = g1;
            }
            pieces.push((at, wall.length()));
            let angle = libm::atan2(wall.direction().y, wall.direction().x);
            let len = wall.length();
            for (a, b) in pieces.into_iter().filter(|(a, b)| b - a > 1e-9) {
                // The wall's own ends run on half a thickness so corners close; a door's gap
                // keeps its full width.
                let h = wall.thickness / 2.0;
                let (a, b) = (
                    if a <= 0.0 { -h } else { a },
                    if b >= len { len + h } else { b },
                );
                let half = (b - a) / 2.0;
                let centre = wall.point((a + b) / 2.0);
                physics.insert_collider(
                    ColliderBuilder::cuboid(half, wall.thickness / 2.0)
                        .translation(rv(centre))
                        .rotation(angle)
                        .friction(0.0),
                    Some(fixed),
                );
            }
        }
        let contacts = room
            .objects
            .iter()
            .map(|o| {
                let depth = contact_depth(o.kind);
                let centre = o.position + o.normal * (depth / 2.0);
                let angle = libm::atan2(o.normal.y, o.normal.x);
                physics.insert_collider(
                    ColliderBuilder::cuboid(depth / 2.0, o.width / 2.0)
                        .translation(rv(centre))
                        .rotation(angle)
                        .sensor(true),
                    Some(fixed),
                )
            })
            .collect();
        let leaves = room
            .doors
            .iter()
            .map(|d| {
                let swing = if d.open { d.open_angle } else { 0.0 };
                let thickness = room.walls[d.wall].thickness * 0.8;
                let body = physics.insert_body(
                    RigidBodyBuilder::kinematic_position_based()
                        .translation(rv(d.hinge))
                        .rotation(d.closed_angle + swing),
                );
                physics.insert_collider(
                    ColliderBuilder::cuboid(d.length / 2.0, thickness / 2.0)
                        .translation(RVec::new(d.length / 2.0, 0.0))
                        .friction(0.0),
                    Some(body),
                );
                Leaf {
                    body,
                    hinge: d.hinge,
                    closed: d.closed_angle,
                    swing,
                    open_angle: d.open_angle,
                    speed: d.speed,
                }
            })
            .collect();
        let robot = physics.insert_body(
            RigidBodyBuilder::dynamic()
                .translation(rv(pose.position))
                .rotation(pose.heading)
                .linear_damping(0.0)
                .angular_damping(0.0),
        );
        physics.insert_collider(
            ColliderBuilder::ball(model.radius)
                .density(40.0)
                .friction(0.0),
            Some(robot),
        );
        let mut world = World {
            physics,
            robot,
            leaves,
            contacts,
            model,
            substeps,
            wheels: (0.0, 0.0),
            endpoint: model.withdrawn,
        };
        // Settle the broad phase so queries see every collider before the first step.
        world.physics.step();
        world
    }

    pub fn model(&self) -> &RobotModel {
        &self.model
    }

    /// The base's pose.
    pub fn pose(&self) -> Pose {
        let body = &self.physics.bodies[self.robot];
        let t = body.translation();
        Pose {
            position: Vector2::new(t.x, t.y),
            heading: body.rotation().angle(),
        }
    }

    /// Current wheel speeds (left, right), m/s.
    pub fn wheels(&self) -> (f64, f64) {
        self.wheels
    }

    /// The endpoint in the torso's frame (forward, left, up).
    pub fn endpoint(&self) -> Vector3<f64> {
        self.endpoint
    }

    /// The endpoint in the room: x, y and height.
    pub fn endpoint_in_room(&self) -> Vector3<f64> {
        let p = self.pose().to_room(self.endpoint.xy());
        Vector3::new(p.x, p.y, self.endpoint.z)
    }

    /// Rotation of door `d` from closed, radians.
    pub fn door_swing(&self, d: usize) -> f64 {
        self.leaves[d].swing
    }

    /// The two ends of door `d`'s leaf (hinge, tip) as it stands.
    pub fn leaf(&self, d: usize, length: f64) -> [Vector2<f64>; 2] {
        let l = &self.leaves[d];
        let a = l.closed + l.swing;
        [
            l.hinge,
            l.hinge + Vector2::new(libm::cos(a), libm::sin(a)) * length,
        ]
    }

    /// One control step of `dt`: wheels towards `wheels` within the acceleration limit, the
    /// endpoint by `endpoint_velocity · dt` (torso frame) within reach and short of any wall,
    /// each door towards open (`door_open[d]`) or shut at its speed.
    pub fn step(
        &mut self,
        dt: f64,
        wheels: (f64, f64),
        endpoint_velocity: Vector3<f64>,
        door_open: &[bool],
    ) -> Motion {
        let before = self.endpoint_in_room();
        // Phase 1: wheels, acceleration-limited.
        let dv = self.model.wheel_accel * dt;
        let towards = |now: f64, want: f64| now + (want - now).clamp(-dv, dv);
        self.wheels = (
            towards(self.wheels.0, wheels.0),
            towards(self.wheels.1, wheels.1),
        );
        let (v, w) = self.model.twist(self.wheels.0, self.wheels.1);
        let sub = dt / f64::from(self.substeps);
        for _ in 0..self.substeps {
            // Phase 2: the base's velocity, set before every substep (a dynamic body, so walls
            // and door leaves stop it).
            let forward = self.pose().forward();
            let body = &mut self.physics.bodies[self.robot];
            body.set_linvel(rv(forward * v), true);
            body.set_angvel(w, true);
            // Phase 3: door leaves swing towards their targets.
            for (d, leaf) in self.leaves.iter_mut().enumerate() {
                let target = if door_open.get(d).copied().unwrap_or(false) {
                    leaf.open_angle
                } else {
                    0.0
                };
                let step = leaf.speed * sub;
                leaf.swing += (target - leaf.swing).clamp(-step, step);
                self.physics.bodies[leaf.body].set_next_kinematic_position(RPose::new(
                    rv(leaf.hinge),
                    leaf.closed + leaf.swing,
                ));
            }
            // Phase 4: integrate.
            self.physics.step();
        }
        // Phase 5: the endpoint, within reach and short of walls and leaves.
        let wanted = self
            .model
            .clamp_reach(self.endpoint + endpoint_velocity * dt);
        self.endpoint = self.short_of_obstacles(wanted);
        let after = self.endpoint_in_room();
        Motion {
            endpoint_delta: after - before,
        }
    }

    /// `local` (torso frame) pulled back along its ray from the torso's centre so that the
    /// endpoint's ball stays outside every solid collider.
    fn short_of_obstacles(&self, local: Vector3<f64>) -> Vector3<f64> {
        let pose = self.pose();
        let reach = local.xy().norm();
        if reach <= 0.0 {
            return local;
        }
        let dir = (pose.to_room(local.xy()) - pose.position) / reach;
        let limit = reach + self.model.endpoint_radius;
        match self.cast(pose.position, dir, limit) {
            Some(toi) => {
                let scale = ((toi - self.model.endpoint_radius) / reach).clamp(0.0, 1.0);
                let xy = local.xy() * scale;
                // Pulled back, but never inside the base's own reach minimum.
                let xy = if xy.x < self.model.reach_min.x {
                    Vector2::new(self.model.reach_min.x, xy.y)
                } else {
                    xy
                };
                Vector3::new(xy.x, xy.y, local.z)
            }
            None => local,
        }
    }

    /// Distance along a ray from `from` in direction `dir` (unit) to the first solid collider
    /// other than the robot, up to `max`.
    pub fn cast(&self, from: Vector2<f64>, dir: Vector2<f64>, max: f64) -> Option<f64> {
        let filter = QueryFilter::default()
            .exclude_sensors()
            .exclude_rigid_body(self.robot);
        self.physics
            .cast_ray(&Ray::new(rv(from), rv(dir)), max, true, filter)
            .map(|(_, toi)| toi)
    }

    /// Objects (indices) whose contact region holds the endpoint's room position (x, y).
    pub fn touching(&self) -> Vec<usize> {
        let e = self.endpoint_in_room();
        let filter = QueryFilter::default().exclude_solids();
        let mut hit: Vec<usize> = self
            .physics
            .intersect_point(RVec::new(e.x, e.y), filter)
            .filter_map(|(h, _)| self.contacts.iter().position(|c| *c == h))
            .collect();
        hit.sort_unstable();
        hit
    }
}
