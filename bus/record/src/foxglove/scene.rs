//! [`Scene`]: an environment drawn as Foxglove scene entities from its spec — the `world`
//! entity (obstacles and walls as line loops, target circles as discs, task features as
//! labelled cubes) and, from each state, the `agent` (the ball, or the robot with an arrow
//! along its heading) and the `trail` of its recent positions in the episode (at most
//! [`TRAIL`], [`TRAIL_STEP`] of the world's size apart, so a scene stays a few kB).
//!
//! The agent's position is the state's variables named `x` and `y`, its heading `heading`;
//! an environment whose spec has no geometry or no `x`/`y` has no scene.

use std::collections::VecDeque;

use skillbus_bus::msg::EnvSpec;

use super::types::{
    ArrowPrimitive, Color, CubePrimitive, KeyValuePair, LINE_LOOP, LINE_STRIP, LinePrimitive, Pose,
    SceneEntity, SceneUpdate, SpherePrimitive, TextPrimitive, Time, Vector3,
};

/// Positions kept in the trail.
pub const TRAIL: usize = 100;
/// A position joins the trail when it is this far (a fraction of the world's size) from
/// the last one, or when it is an episode's first.
pub const TRAIL_STEP: f64 = 0.01;

const WALL: Color = Color::rgb(0.75, 0.75, 0.8);
const TARGET: Color = Color::rgb(0.2, 0.8, 0.3);
const AGENT: Color = Color::rgb(0.95, 0.35, 0.2);
const FEATURE: Color = Color::rgb(0.3, 0.55, 0.95);
const LABEL: Color = Color::rgb(1.0, 1.0, 1.0);

/// An environment's scene and the trail of the current episode.
#[derive(Debug, Clone)]
pub struct Scene {
    world: SceneEntity,
    x: usize,
    y: usize,
    heading: Option<usize>,
    /// The agent's radius, and the size that scales lines and labels.
    radius: f64,
    scale: f64,
    trail: VecDeque<Vector3>,
    episode: Option<u64>,
    yaw: Option<f64>,
    /// The agent's last position.
    here: [f64; 2],
}

impl Scene {
    /// The scene of `env` with spec `spec`; `None` when it has nothing to draw.
    pub fn new(env: &str, spec: &EnvSpec) -> Option<Scene> {
        let geometry = spec.geometry.as_ref()?;
        let var = |name: &str| spec.variables.iter().position(|v| v.name == name);
        let (x, y) = (var("x")?, var("y")?);
        let [x0, y0, x1, y1] = geometry.bounds.unwrap_or([0.0, 0.0, 1.0, 1.0]);
        let scale = (x1 - x0).max(y1 - y0).max(f64::MIN_POSITIVE);
        let flat = |x: f64, y: f64| Vector3 { x, y, z: 0.0 };
        let mut world = SceneEntity::new("world", Time::default());
        world.metadata = vec![
            KeyValuePair {
                key: "env".into(),
                value: env.to_owned(),
            },
            KeyValuePair {
                key: "kind".into(),
                value: spec.kind.clone(),
            },
        ];
        world.lines.push(LinePrimitive {
            kind: LINE_LOOP,
            pose: Pose::at(0.0, 0.0, 0.0, 0.0),
            thickness: scale * 0.003,
            scale_invariant: false,
            points: vec![flat(x0, y0), flat(x1, y0), flat(x1, y1), flat(x0, y1)],
            color: Color { a: 0.4, ..WALL },
            colors: vec![],
            indices: vec![],
        });
        for p in &geometry.polygons {
            world.lines.push(LinePrimitive {
                kind: LINE_LOOP,
                pose: Pose::at(0.0, 0.0, 0.0, 0.0),
                thickness: scale * 0.004,
                scale_invariant: false,
                points: p.points.iter().map(|q| flat(q[0], q[1])).collect(),
                color: WALL,
                colors: vec![],
                indices: vec![],
            });
        }
        let mut radius = scale * 0.02;
        for (name, c, r) in &geometry.circles {
            if name == "ball" {
                radius = *r;
                continue;
            }
            world.spheres.push(SpherePrimitive {
                pose: Pose::at(c[0], c[1], 0.0, 0.0),
                size: Vector3 {
                    x: 2.0 * r,
                    y: 2.0 * r,
                    z: scale * 0.002,
                },
                color: TARGET,
            });
            world.texts.push(label(name, c[0], c[1] + r, scale));
        }
        for f in &geometry.features {
            let side = scale * 0.02;
            world.cubes.push(CubePrimitive {
                pose: Pose::at(
                    f.position[0],
                    f.position[1],
                    f.height,
                    f.normal[1].atan2(f.normal[0]),
                ),
                size: Vector3 {
                    x: side,
                    y: side,
                    z: side,
                },
                color: FEATURE,
            });
            world.texts.push(label(
                &format!("{} ({})", f.name, f.kind),
                f.position[0] + f.normal[0] * side * 2.0,
                f.position[1] + f.normal[1] * side * 2.0,
                scale,
            ));
        }
        Some(Scene {
            world,
            x,
            y,
            heading: var("heading"),
            radius,
            scale,
            trail: VecDeque::with_capacity(TRAIL),
            episode: None,
            yaw: None,
            here: [0.0, 0.0],
        })
    }

    /// The `world` entity at `time`.
    pub fn world(&self, time: Time) -> SceneUpdate {
        let mut world = self.world.clone();
        world.timestamp = time;
        SceneUpdate {
            deletions: vec![],
            entities: vec![world],
        }
    }

    /// Adds the agent's position in `state` of `episode` to the trail (a new episode starts
    /// a new trail); `false` when the state is too short to have one.
    pub fn push(&mut self, episode: u64, state: &[f64]) -> bool {
        let (Some(&x), Some(&y)) = (state.get(self.x), state.get(self.y)) else {
            return false;
        };
        if self.episode != Some(episode) {
            self.episode = Some(episode);
            self.trail.clear();
        }
        self.here = [x, y];
        self.yaw = self.heading.and_then(|h| state.get(h).copied());
        let far = self
            .trail
            .back()
            .is_none_or(|p| (p.x - x).hypot(p.y - y) >= TRAIL_STEP * self.scale);
        if far {
            if self.trail.len() == TRAIL {
                self.trail.pop_front();
            }
            self.trail.push_back(Vector3 { x, y, z: 0.0 });
        }
        true
    }

    /// The `agent` at its last position and its `trail`, at `time`; `None` before any.
    pub fn agent(&self, time: Time) -> Option<SceneUpdate> {
        self.episode?;
        let [x, y] = self.here;
        let mut agent = SceneEntity::new("agent", time);
        agent.metadata = vec![KeyValuePair {
            key: "episode".into(),
            value: self.episode.unwrap_or(0).to_string(),
        }];
        let d = 2.0 * self.radius;
        agent.spheres.push(SpherePrimitive {
            pose: Pose::at(x, y, self.radius, self.yaw.unwrap_or(0.0)),
            size: Vector3 { x: d, y: d, z: d },
            color: AGENT,
        });
        if let Some(yaw) = self.yaw {
            agent.arrows.push(ArrowPrimitive {
                pose: Pose::at(x, y, self.radius, yaw),
                shaft_length: 1.5 * self.radius,
                shaft_diameter: 0.3 * self.radius,
                head_length: 0.8 * self.radius,
                head_diameter: 0.8 * self.radius,
                color: LABEL,
            });
        }
        let mut trail = SceneEntity::new("trail", time);
        trail.lines.push(LinePrimitive {
            kind: LINE_STRIP,
            pose: Pose::at(0.0, 0.0, 0.0, 0.0),
            thickness: self.scale * 0.003,
            scale_invariant: false,
            points: self
                .trail
                .iter()
                .copied()
                .chain([Vector3 { x, y, z: 0.0 }])
                .collect(),
            color: Color { a: 0.6, ..AGENT },
            colors: vec![],
            indices: vec![],
        });
        Some(SceneUpdate {
            deletions: vec![],
            entities: vec![agent, trail],
        })
    }
}

fn label(text: &str, x: f64, y: f64, scale: f64) -> TextPrimitive {
    TextPrimitive {
        pose: Pose::at(x, y, 0.0, 0.0),
        billboard: true,
        font_size: scale * 0.03,
        scale_invariant: false,
        color: LABEL,
        text: text.to_owned(),
    }
}
