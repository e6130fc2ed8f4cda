//! The Red Room's state vector, its task features and the abstraction library of seed §6.1.1.
//!
//! State, in order:
//! * the base: `x`, `y`, `heading`, `wheel.left`, `wheel.right`;
//! * the endpoint in the torso's frame: `endpoint.x` (forward), `endpoint.y` (left),
//!   `endpoint.z` (height);
//! * the room's bits, `bit.{object}` then `bit.{door}.open` (0 or 1);
//! * per feature (objects, then door entrances), [`PER_FEATURE`] variables: `{f}.visible`,
//!   the torso variables `{f}.distance` (torso to centroid), `{f}.wall_distance` (torso to the
//!   feature's wall, positive in front of it), `{f}.angle` (heading against the direction
//!   into the wall: 0 when facing the wall squarely), and the endpoint variables
//!   `{f}.endpoint_n`, `{f}.endpoint_t`, `{f}.endpoint_z` (the endpoint minus the centroid
//!   along the normal, along the wall, and in height). While a feature is out of sight its
//!   variables hold their last sighting (0 before the first) and `{f}.visible` is 0.

use std::f64::consts::PI;

use nalgebra::Vector2;
use skillbus_wire::msg::{Abstraction, Feature, FourierKind, FourierSpec, StateFeature, VarSpec};

use super::robot::RobotModel;
use super::room::Room;

/// Variables per feature: visible, three torso variables, three endpoint variables.
pub const PER_FEATURE: usize = 7;
/// Variables before the room's bits.
pub const BASE_VARS: usize = 8;
/// Index of `{f}.distance` within a feature's block (then wall distance and angle).
pub const TORSO: usize = 1;
/// Index of `{f}.endpoint_n` within a feature's block (then `_t` and `_z`).
pub const ENDPOINT: usize = 4;

/// A feature of the room as perception sees it.
#[derive(Debug, Clone, PartialEq)]
pub struct FeatureGeom {
    pub name: String,
    pub kind: String,
    pub position: Vector2<f64>,
    pub normal: Vector2<f64>,
    pub height: f64,
    /// For a door's entrance, the door's index: it is seen only through the open gap.
    pub door: Option<usize>,
}

impl FeatureGeom {
    pub fn to_wire(&self) -> Feature {
        Feature {
            name: self.name.clone(),
            kind: self.kind.clone(),
            position: [self.position.x, self.position.y],
            normal: [self.normal.x, self.normal.y],
            height: self.height,
        }
    }
}

/// The room's features: its objects, then its doors' entrances.
pub fn features(room: &Room) -> Vec<FeatureGeom> {
    let objects = room.objects.iter().map(|o| FeatureGeom {
        name: o.name.clone(),
        kind: o.kind.name().to_owned(),
        position: o.position,
        normal: o.normal,
        height: o.height,
        door: None,
    });
    let entrances = room.doors.iter().enumerate().map(|(d, door)| FeatureGeom {
        name: door.entrance_name.clone(),
        kind: "entrance".to_owned(),
        position: door.entrance,
        normal: door.entrance_normal,
        height: 0.0,
        door: Some(d),
    });
    objects.chain(entrances).collect()
}

/// Where things are in the state vector of a room.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Layout {
    pub bits: usize,
    pub features: usize,
}

impl Layout {
    pub fn of(room: &Room) -> Layout {
        Layout {
            bits: room.objects.len() + room.doors.len(),
            features: room.objects.len() + room.doors.len(),
        }
    }

    pub fn dim(&self) -> usize {
        BASE_VARS + self.bits + self.features * PER_FEATURE
    }

    /// Index of bit `b`.
    pub fn bit(&self, b: usize) -> usize {
        BASE_VARS + b
    }

    /// Index of the first variable (`visible`) of feature `f`.
    pub fn feature(&self, f: usize) -> usize {
        BASE_VARS + self.bits + f * PER_FEATURE
    }
}

/// The state variables with their bounds.
pub fn variables(room: &Room, model: &RobotModel) -> Vec<VarSpec> {
    let [x0, y0, x1, y1] = room.bounds();
    let diag = ((x1 - x0).powi(2) + (y1 - y0).powi(2)).sqrt();
    let var = |name: String, low: f64, high: f64| VarSpec { name, low, high };
    let mut v = vec![
        var("x".into(), x0, x1),
        var("y".into(), y0, y1),
        var("heading".into(), -PI, PI),
        var("wheel.left".into(), -model.wheel_speed, model.wheel_speed),
        var("wheel.right".into(), -model.wheel_speed, model.wheel_speed),
        var("endpoint.x".into(), model.reach_min.x, model.reach_max.x),
        var("endpoint.y".into(), model.reach_min.y, model.reach_max.y),
        var("endpoint.z".into(), model.reach_min.z, model.reach_max.z),
    ];
    v.extend(
        room.bit_names()
            .into_iter()
            .map(|b| var(format!("bit.{b}"), 0.0, 1.0)),
    );
    for f in features(room) {
        let n = &f.name;
        v.push(var(format!("{n}.visible"), 0.0, 1.0));
        v.push(var(format!("{n}.distance"), 0.0, diag));
        v.push(var(format!("{n}.wall_distance"), -diag, diag));
        v.push(var(format!("{n}.angle"), -PI, PI));
        v.push(var(format!("{n}.endpoint_n"), -diag, diag));
        v.push(var(format!("{n}.endpoint_t"), -diag, diag));
        v.push(var(
            format!("{n}.endpoint_z"),
            -model.reach_max.z,
            model.reach_max.z,
        ));
    }
    v
}

/// The abstraction library (seed §6.1.1): per feature, `torso-{f}` over its three torso
/// variables and `endpoint-{f}` over its three endpoint variables, each with a first-order
/// Fourier basis. The feature's kind, which skills bind to, is in the spec's geometry.
pub fn abstraction_library(room: &Room, model: &RobotModel) -> Vec<Abstraction> {
    let vars = variables(room, model);
    let layout = Layout::of(room);
    let fourier = FourierSpec {
        order: 1,
        kind: FourierKind::Full,
    };
    features(room)
        .iter()
        .enumerate()
        .flat_map(|(f, feature)| {
            let base = layout.feature(f);
            [("torso", base + TORSO), ("endpoint", base + ENDPOINT)].map(|(modality, first)| {
                let idx: Vec<usize> = (first..first + 3).collect();
                Abstraction {
                    name: format!("{modality}-{}", feature.name),
                    features: idx.iter().map(|&i| StateFeature::Var(i as u32)).collect(),
                    bounds: idx.iter().map(|&i| (vars[i].low, vars[i].high)).collect(),
                    actions: None,
                    fourier,
                }
            })
        })
        .collect()
}
