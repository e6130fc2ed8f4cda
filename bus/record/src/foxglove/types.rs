//! The Foxglove message types the recorder writes, as JSON: `foxglove.SceneUpdate` (with its
//! entities and primitives) and `foxglove.Log`. Field names and meanings follow Foxglove's
//! published schemas; every field is always written (the schemas require them all).

use serde::Serialize;

/// A time or duration: `{sec, nsec}`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct Time {
    pub sec: u32,
    pub nsec: u32,
}

impl Time {
    /// From nanoseconds since the Unix epoch (seconds saturate in 2106).
    pub fn from_ns(ns: u64) -> Time {
        Time {
            sec: u32::try_from(ns / 1_000_000_000).unwrap_or(u32::MAX),
            nsec: u32::try_from(ns % 1_000_000_000).unwrap_or(0),
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Vector3 {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Quaternion {
    pub x: f64,
    pub y: f64,
    pub z: f64,
    pub w: f64,
}

impl Quaternion {
    /// A rotation by `yaw` radians about z.
    pub fn yaw(yaw: f64) -> Quaternion {
        let h = yaw / 2.0;
        Quaternion {
            x: 0.0,
            y: 0.0,
            z: h.sin(),
            w: h.cos(),
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Pose {
    pub position: Vector3,
    pub orientation: Quaternion,
}

impl Pose {
    /// At `(x, y, z)`, turned by `yaw` about z.
    pub fn at(x: f64, y: f64, z: f64, yaw: f64) -> Pose {
        Pose {
            position: Vector3 { x, y, z },
            orientation: Quaternion::yaw(yaw),
        }
    }
}

/// RGBA in `[0, 1]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Color {
    pub r: f64,
    pub g: f64,
    pub b: f64,
    pub a: f64,
}

impl Color {
    pub const fn rgb(r: f64, g: f64, b: f64) -> Color {
        Color { r, g, b, a: 1.0 }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CubePrimitive {
    pub pose: Pose,
    pub size: Vector3,
    pub color: Color,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SpherePrimitive {
    pub pose: Pose,
    pub size: Vector3,
    pub color: Color,
}

/// `type`: 0 line strip, 1 line loop, 2 line list.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LinePrimitive {
    #[serde(rename = "type")]
    pub kind: u8,
    pub pose: Pose,
    pub thickness: f64,
    pub scale_invariant: bool,
    pub points: Vec<Vector3>,
    pub color: Color,
    pub colors: Vec<Color>,
    pub indices: Vec<u32>,
}

pub const LINE_STRIP: u8 = 0;
pub const LINE_LOOP: u8 = 1;

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ArrowPrimitive {
    pub pose: Pose,
    pub shaft_length: f64,
    pub shaft_diameter: f64,
    pub head_length: f64,
    pub head_diameter: f64,
    pub color: Color,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TextPrimitive {
    pub pose: Pose,
    pub billboard: bool,
    pub font_size: f64,
    pub scale_invariant: bool,
    pub color: Color,
    pub text: String,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct KeyValuePair {
    pub key: String,
    pub value: String,
}

/// An empty list of a primitive kind the recorder never draws (cylinders, triangles, models).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub enum Never {}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SceneEntity {
    pub timestamp: Time,
    pub frame_id: String,
    /// Replaces the earlier entity of this id on the topic.
    pub id: String,
    /// Zero: until replaced.
    pub lifetime: Time,
    pub frame_locked: bool,
    pub metadata: Vec<KeyValuePair>,
    pub arrows: Vec<ArrowPrimitive>,
    pub cubes: Vec<CubePrimitive>,
    pub spheres: Vec<SpherePrimitive>,
    pub cylinders: Vec<Never>,
    pub lines: Vec<LinePrimitive>,
    pub triangles: Vec<Never>,
    pub texts: Vec<TextPrimitive>,
    pub models: Vec<Never>,
}

impl SceneEntity {
    /// An entity in frame `world` with no primitives yet.
    pub fn new(id: &str, timestamp: Time) -> SceneEntity {
        SceneEntity {
            timestamp,
            frame_id: "world".to_owned(),
            id: id.to_owned(),
            lifetime: Time::default(),
            frame_locked: false,
            metadata: Vec::new(),
            arrows: Vec::new(),
            cubes: Vec::new(),
            spheres: Vec::new(),
            cylinders: Vec::new(),
            lines: Vec::new(),
            triangles: Vec::new(),
            texts: Vec::new(),
            models: Vec::new(),
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SceneEntityDeletion {
    pub timestamp: Time,
    /// 0: the entity `id`; 1: every entity.
    #[serde(rename = "type")]
    pub kind: u8,
    pub id: String,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SceneUpdate {
    pub deletions: Vec<SceneEntityDeletion>,
    pub entities: Vec<SceneEntity>,
}

/// `level`: 1 debug, 2 info, 3 warning, 4 error, 5 fatal.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Log {
    pub timestamp: Time,
    pub level: u8,
    pub message: String,
    pub name: String,
    pub file: String,
    pub line: u32,
}

pub const INFO: u8 = 2;
pub const WARNING: u8 = 3;
