//! A room description: walls, doors, typed objects with their rules, and the start region;
//! read from TOML (so a user can draw new rooms) and checked before any physics is built.
//!
//! Coordinates are metres in the room's plane (x right, y up), heights are metres above the
//! floor, angles are radians. An object sits on one side of a wall: `at` metres from the
//! wall's `from` end, on its `left` (the default) or `right` side looking from `from` to `to`;
//! its normal points out of the wall on that side.

use std::collections::HashSet;

use nalgebra::Vector2;
use serde::Deserialize;
use toml::Spanned;

use super::connect::door_separates;
use super::error::{RoomError, RoomErrorKind};
use super::robot::RobotModel;

/// How an object is actuated (seed §6.1.2.1): buttons and switches by pushing the endpoint
/// outwards into them, handles by pulling it down while touching them. A lever is a handle:
/// the seed's two tasks share their object types (§6.1.2.2), so a room file's `lever` is read
/// as `handle`, and a skill that pulls task 1's handle pulls task 2's lever.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ObjectKind {
    Button,
    Switch,
    Handle,
}

/// The endpoint motion that actuates an object.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Motion {
    /// Towards the wall, along the object's inward normal.
    Push,
    /// Downwards.
    PullDown,
}

impl ObjectKind {
    pub const ALL: [ObjectKind; 3] = [ObjectKind::Button, ObjectKind::Switch, ObjectKind::Handle];

    pub fn name(self) -> &'static str {
        match self {
            ObjectKind::Button => "button",
            ObjectKind::Switch => "switch",
            ObjectKind::Handle => "handle",
        }
    }

    pub fn motion(self) -> Motion {
        match self {
            ObjectKind::Button | ObjectKind::Switch => Motion::Push,
            ObjectKind::Handle => Motion::PullDown,
        }
    }

    /// Buttons flip their bit on every press; the others set it once (seed §6.1.2.1).
    fn toggles_by_default(self) -> bool {
        self == ObjectKind::Button
    }
}

/// A straight wall of some thickness and height.
#[derive(Debug, Clone, PartialEq)]
pub struct Wall {
    pub name: String,
    pub from: Vector2<f64>,
    pub to: Vector2<f64>,
    pub thickness: f64,
    pub height: f64,
}

impl Wall {
    pub fn length(&self) -> f64 {
        (self.to - self.from).norm()
    }

    /// Unit vector from `from` to `to`.
    pub fn direction(&self) -> Vector2<f64> {
        (self.to - self.from) / self.length()
    }

    /// Unit normal on the given side (left: the direction turned a quarter anticlockwise).
    pub fn normal(&self, side: Side) -> Vector2<f64> {
        let d = self.direction();
        match side {
            Side::Left => Vector2::new(-d.y, d.x),
            Side::Right => Vector2::new(d.y, -d.x),
        }
    }

    /// The point `at` metres along the wall's centre line.
    pub fn point(&self, at: f64) -> Vector2<f64> {
        self.from + self.direction() * at
    }
}

/// A side of a wall, looking from its `from` end to its `to` end.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Side {
    Left,
    Right,
}

/// A door: a gap in a wall closed by a leaf that swings about a hinge at one end of the gap.
#[derive(Debug, Clone, PartialEq)]
pub struct Door {
    pub name: String,
    /// Index of its wall in [`Room::walls`].
    pub wall: usize,
    /// The gap, as distances along the wall from its `from` end.
    pub gap: (f64, f64),
    pub hinge: Vector2<f64>,
    /// Angle of the leaf (from hinge to tip) when closed, radians.
    pub closed_angle: f64,
    /// Signed rotation from closed to open, radians.
    pub open_angle: f64,
    /// Angular speed of the leaf, rad/s.
    pub speed: f64,
    pub length: f64,
    /// The door's entrance feature: its name, the gap's centre on the wall's face, and its
    /// normal pointing to the side the robot enters from.
    pub entrance_name: String,
    pub entrance: Vector2<f64>,
    pub entrance_normal: Vector2<f64>,
    /// Whether it starts open.
    pub open: bool,
}

/// What actuating an object does to the room's bits.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Rule {
    /// Flip the bit on every actuation (else set it once).
    pub toggles: bool,
    /// Bits (indices into [`Room::bit_names`]) that must be set for the actuation to count.
    pub requires: Vec<usize>,
    /// Bits that must be clear for it to count.
    pub forbids: Vec<usize>,
    /// Doors (indices into [`Room::doors`]) it opens or closes.
    pub opens: Vec<usize>,
    pub closes: Vec<usize>,
    /// Setting this object's bit ends the episode.
    pub goal: bool,
}

/// A typed object on a wall.
#[derive(Debug, Clone, PartialEq)]
pub struct Object {
    pub name: String,
    pub kind: ObjectKind,
    /// Centroid on the wall's face.
    pub position: Vector2<f64>,
    /// Unit normal of the wall at the object, pointing into the room.
    pub normal: Vector2<f64>,
    pub height: f64,
    /// Extent along the wall.
    pub width: f64,
    pub rule: Rule,
}

/// Where episodes start: the robot's centre uniformly in a rectangle, its heading uniformly
/// in an interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StartRegion {
    pub min: Vector2<f64>,
    pub max: Vector2<f64>,
    pub heading: (f64, f64),
}

/// A checked room description.
#[derive(Debug, Clone, PartialEq)]
pub struct Room {
    pub name: String,
    pub walls: Vec<Wall>,
    pub doors: Vec<Door>,
    pub objects: Vec<Object>,
    pub start: StartRegion,
}

impl Room {
    /// The room's state bits: one per object (in order), then one per door (set when open).
    pub fn bit_names(&self) -> Vec<String> {
        self.objects
            .iter()
            .map(|o| o.name.clone())
            .chain(self.doors.iter().map(|d| format!("{}.open", d.name)))
            .collect()
    }

    /// Bit index of door `d`.
    pub fn door_bit(&self, d: usize) -> usize {
        self.objects.len() + d
    }

    /// The bounding box of every wall, `[x_min, y_min, x_max, y_max]`.
    pub fn bounds(&self) -> [f64; 4] {
        let mut b = [
            f64::INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NEG_INFINITY,
        ];
        for w in &self.walls {
            let h = w.thickness / 2.0;
            for p in [w.from, w.to] {
                b[0] = b[0].min(p.x - h);
                b[1] = b[1].min(p.y - h);
                b[2] = b[2].max(p.x + h);
                b[3] = b[3].max(p.y + h);
            }
        }
        b
    }

    /// Parses and checks a room description; `file` names it in errors.
    ///
    /// # Errors
    /// A [`RoomError`] naming the file, the line and column of the offending table and the
    /// problem: TOML syntax, unknown keys, bad values, duplicate names, objects on no wall,
    /// overlapping objects, a door that closes nothing, rules naming unknown bits, no goal.
    pub fn parse(text: &str, file: &str) -> Result<Room, RoomError> {
        let raw: RoomFile = toml::from_str(text).map_err(|e| RoomError {
            file: file.to_owned(),
            at: e.span().map(|s| line_col(text, s.start)),
            kind: RoomErrorKind::Syntax(e.message().to_owned()),
        })?;
        Builder { text, file }.build(raw)
    }
}

/// 1-based line and column of byte offset `at` in `text`.
fn line_col(text: &str, at: usize) -> (usize, usize) {
    let before = &text[..at.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before
        .rfind('\n')
        .map_or(before.len(), |i| before.len() - i - 1)
        + 1;
    (line, column)
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RoomFile {
    name: String,
    #[serde(default = "default_thickness")]
    wall_thickness: f64,
    #[serde(default = "default_wall_height")]
    wall_height: f64,
    wall: Vec<Spanned<WallFile>>,
    #[serde(default)]
    door: Vec<Spanned<DoorFile>>,
    object: Vec<Spanned<ObjectFile>>,
    start: Spanned<StartFile>,
}

fn default_thickness() -> f64 {
    0.1
}

fn default_wall_height() -> f64 {
    1.5
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct WallFile {
    name: String,
    from: [f64; 2],
    to: [f64; 2],
}

#[derive(Debug, Deserialize, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
enum HingeEnd {
    From,
    To,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct DoorFile {
    name: String,
    /// Name of the entrance feature (default `{name}-entrance`).
    entrance: Option<String>,
    wall: String,
    /// The gap, in metres along the wall from its `from` end.
    from: f64,
    to: f64,
    #[serde(default = "default_hinge")]
    hinge: HingeEnd,
    /// The side the robot enters from (the entrance feature faces it).
    #[serde(default = "default_side")]
    side: Side,
    /// Signed rotation of the leaf from closed to open, radians (positive anticlockwise).
    open_angle: f64,
    #[serde(default = "default_door_speed")]
    speed: f64,
    #[serde(default)]
    open: bool,
}

fn default_hinge() -> HingeEnd {
    HingeEnd::From
}

fn default_side() -> Side {
    Side::Left
}

fn default_door_speed() -> f64 {
    1.0
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ObjectFile {
    name: String,
    #[serde(rename = "type")]
    kind: String,
    wall: String,
    at: f64,
    height: f64,
    #[serde(default = "default_side")]
    side: Side,
    #[serde(default = "default_object_width")]
    width: f64,
    toggles: Option<bool>,
    #[serde(default)]
    requires: Vec<String>,
    #[serde(default)]
    forbids: Vec<String>,
    #[serde(default)]
    opens: Vec<String>,
    #[serde(default)]
    closes: Vec<String>,
    #[serde(default)]
    goal: bool,
}

fn default_object_width() -> f64 {
    0.2
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct StartFile {
    min: [f64; 2],
    max: [f64; 2],
    #[serde(default = "default_heading")]
    heading: [f64; 2],
}

fn default_heading() -> [f64; 2] {
    [-std::f64::consts::PI, std::f64::consts::PI]
}

struct Builder<'a> {
    text: &'a str,
    file: &'a str,
}

impl Builder<'_> {
    fn err(&self, span: Option<std::ops::Range<usize>>, kind: RoomErrorKind) -> RoomError {
        RoomError {
            file: self.file.to_owned(),
            at: span.map(|s| line_col(self.text, s.start)),
            kind,
        }
    }

    fn positive(
        &self,
        span: &std::ops::Range<usize>,
        what: String,
        value: f64,
    ) -> Result<f64, RoomError> {
        if value.is_finite() && value > 0.0 {
            Ok(value)
        } else {
            Err(self.err(
                Some(span.clone()),
                RoomErrorKind::BadValue {
                    what,
                    must: "positive and finite",
                    value,
                },
            ))
        }
    }

    fn finite(
        &self,
        span: &std::ops::Range<usize>,
        what: String,
        values: &[f64],
    ) -> Result<(), RoomError> {
        match values.iter().find(|v| !v.is_finite()) {
            None => Ok(()),
            Some(&value) => Err(self.err(
                Some(span.clone()),
                RoomErrorKind::BadValue {
                    what,
                    must: "finite",
                    value,
                },
            )),
        }
    }

    fn build(&self, raw: RoomFile) -> Result<Room, RoomError> {
        let whole = 0..0;
        self.positive(&whole, "wall_thickness".into(), raw.wall_thickness)
            .map_err(|e| RoomError { at: None, ..e })?;
        self.positive(&whole, "wall_height".into(), raw.wall_height)
            .map_err(|e| RoomError { at: None, ..e })?;
        let mut names = HashSet::new();
        let mut unique = |name: &str, span: &std::ops::Range<usize>| {
            if names.insert(name.to_owned()) {
                Ok(())
            } else {
                Err(self.err(
                    Some(span.clone()),
                    RoomErrorKind::DuplicateName(name.to_owned()),
                ))
            }
        };

        let mut walls = Vec::with_capacity(raw.wall.len());
        for w in &raw.wall {
            let span = w.span();
            let w = w.get_ref();
            unique(&w.name, &span)?;
            self.finite(
                &span,
                format!("wall `{}` coordinates", w.name),
                &[w.from[0], w.from[1], w.to[0], w.to[1]],
            )?;
            let wall = Wall {
                name: w.name.clone(),
                from: Vector2::new(w.from[0], w.from[1]),
                to: Vector2::new(w.to[0], w.to[1]),
                thickness: raw.wall_thickness,
                height: raw.wall_height,
            };
            self.positive(&span, format!("wall `{}` length", w.name), wall.length())?;
            walls.push(wall);
        }
        let wall_index = |name: &str| walls.iter().position(|w| w.name == name);

        let mut doors = Vec::with_capacity(raw.door.len());
        for d in &raw.door {
            let span = d.span();
            let d = d.get_ref();
            unique(&d.name, &span)?;
            let entrance_name = d
                .entrance
                .clone()
                .unwrap_or_else(|| format!("{}-entrance", d.name));
            unique(&entrance_name, &span)?;
            self.finite(
                &span,
                format!("door `{}`", d.name),
                &[d.from, d.to, d.open_angle],
            )?;
            let speed = self.positive(&span, format!("door `{}` speed", d.name), d.speed)?;
            let Some(wi) = wall_index(&d.wall) else {
                return Err(self.err(
                    Some(span),
                    RoomErrorKind::OnNoWall {
                        name: d.name.clone(),
                        why: format!("there is no wall `{}`", d.wall),
                    },
                ));
            };
            let wall = &walls[wi];
            if !(0.0 <= d.from && d.from < d.to && d.to <= wall.length()) {
                return Err(self.err(
                    Some(span),
                    RoomErrorKind::OnNoWall {
                        name: d.name.clone(),
                        why: format!(
                            "its gap {}..{} m is not within wall `{}` (0..{:.3} m)",
                            d.from,
                            d.to,
                            wall.name,
                            wall.length()
                        ),
                    },
                ));
            }
            let diameter = 2.0 * RobotModel::default().radius;
            if d.to - d.from <= diameter {
                return Err(self.err(
                    Some(span),
                    RoomErrorKind::BadValue {
                        what: format!("door `{}`'s gap", d.name),
                        must: "wider than the robot (0.5 m)",
                        value: d.to - d.from,
                    },
                ));
            }
            let (hinge_at, tip_at) = match d.hinge {
                HingeEnd::From => (d.from, d.to),
                HingeEnd::To => (d.to, d.from),
            };
            let hinge = wall.point(hinge_at);
            let leaf = wall.point(tip_at) - hinge;
            let centre = wall.point((d.from + d.to) / 2.0);
            doors.push(Door {
                name: d.name.clone(),
                wall: wi,
                gap: (d.from, d.to),
                hinge,
                closed_angle: leaf.y.atan2(leaf.x),
                open_angle: d.open_angle,
                speed,
                length: d.to - d.from,
                entrance_name,
                entrance: centre + wall.normal(d.side) * (wall.thickness / 2.0),
                entrance_normal: wall.normal(d.side),
                open: d.open,
            });
        }

        let mut objects = Vec::with_capacity(raw.object.len());
        for o in &raw.object {
            let span = o.span();
            let o = o.get_ref();
            unique(&o.name, &span)?;
            self.finite(&span, format!("object `{}`", o.name), &[o.at])?;
            let height = self.positive(&span, format!("object `{}` height", o.name), o.height)?;
            let width = self.positive(&span, format!("object `{}` width", o.name), o.width)?;
            let type_name = if o.kind == "lever" {
                "handle"
            } else {
                o.kind.as_str()
            };
            let kind = ObjectKind::ALL
                .into_iter()
                .find(|k| k.name() == type_name)
                .ok_or_else(|| {
                    self.err(
                        Some(span.clone()),
                        RoomErrorKind::UnknownType(o.kind.clone()),
                    )
                })?;
            let on_no_wall = |why: String| {
                self.err(
                    Some(span.clone()),
                    RoomErrorKind::OnNoWall {
                        name: o.name.clone(),
                        why,
                    },
                )
            };
            let wi = wall_index(&o.wall)
                .ok_or_else(|| on_no_wall(format!("there is no wall `{}`", o.wall)))?;
            let wall = &walls[wi];
            let half = width / 2.0;
            if o.at - half < 0.0 || o.at + half > wall.length() {
                return Err(on_no_wall(format!(
                    "at = {} m (width {width} m) does not fit on wall `{}` (0..{:.3} m)",
                    o.at,
                    wall.name,
                    wall.length()
                )));
            }
            if height > wall.height {
                return Err(on_no_wall(format!(
                    "height {height} m is above wall `{}` ({} m high)",
                    wall.name, wall.height
                )));
            }
            if let Some(d) = doors
                .iter()
                .find(|d| d.wall == wi && o.at + half > d.gap.0 && o.at - half < d.gap.1)
            {
                return Err(on_no_wall(format!(
                    "at = {} m lies in door `{}`'s gap",
                    o.at, d.name
                )));
            }
            let normal = wall.normal(o.side);
            objects.push(Object {
                name: o.name.clone(),
                kind,
                position: wall.point(o.at) + normal * (wall.thickness / 2.0),
                normal,
                height,
                width,
                rule: Rule {
                    toggles: o.toggles.unwrap_or(kind.toggles_by_default()),
                    goal: o.goal,
                    ..Rule::default()
                },
            });
        }
        for (i, a) in objects.iter().enumerate() {
            for b in &objects[i + 1..] {
                let apart = (a.position - b.position).norm();
                if apart < (a.width + b.width) / 2.0 {
                    let span = raw.object.iter().find(|o| o.get_ref().name == b.name);
                    return Err(self.err(
                        span.map(|s| s.span()),
                        RoomErrorKind::Overlap(a.name.clone(), b.name.clone(), apart),
                    ));
                }
            }
        }

        // Rules name bits (objects, then doors) and doors.
        let bit_of = |name: &str| {
            objects.iter().position(|o| o.name == name).or_else(|| {
                doors
                    .iter()
                    .position(|d| d.name == name)
                    .map(|d| objects.len() + d)
            })
        };
        let door_of = |name: &str| doors.iter().position(|d| d.name == name);
        let mut rules = Vec::with_capacity(objects.len());
        for o in &raw.object {
            let span = o.span();
            let o = o.get_ref();
            let unknown = |field: &'static str, name: &str| {
                self.err(
                    Some(span.clone()),
                    RoomErrorKind::UnknownBit {
                        object: o.name.clone(),
                        field,
                        name: name.to_owned(),
                    },
                )
            };
            let bits =
                |field: &'static str, list: &[String], find: &dyn Fn(&str) -> Option<usize>| {
                    list.iter()
                        .map(|n| find(n).ok_or_else(|| unknown(field, n)))
                        .collect::<Result<Vec<_>, _>>()
                };
            rules.push((
                bits("requires", &o.requires, &bit_of)?,
                bits("forbids", &o.forbids, &bit_of)?,
                bits("opens", &o.opens, &door_of)?,
                bits("closes", &o.closes, &door_of)?,
            ));
        }
        for (object, (requires, forbids, opens, closes)) in objects.iter_mut().zip(rules) {
            object.rule.requires = requires;
            object.rule.forbids = forbids;
            object.rule.opens = opens;
            object.rule.closes = closes;
        }
        if !objects.iter().any(|o| o.rule.goal) {
            return Err(self.err(None, RoomErrorKind::NoGoal));
        }

        let start_span = raw.start.span();
        let s = raw.start.get_ref();
        self.finite(
            &start_span,
            "start".into(),
            &[
                s.min[0],
                s.min[1],
                s.max[0],
                s.max[1],
                s.heading[0],
                s.heading[1],
            ],
        )?;
        if !(s.min[0] <= s.max[0] && s.min[1] <= s.max[1] && s.heading[0] <= s.heading[1]) {
            return Err(self.err(
                Some(start_span),
                RoomErrorKind::BadStart("has a minimum above its maximum".into()),
            ));
        }
        let room = Room {
            name: raw.name,
            walls,
            doors,
            objects,
            start: StartRegion {
                min: Vector2::new(s.min[0], s.min[1]),
                max: Vector2::new(s.max[0], s.max[1]),
                heading: (s.heading[0], s.heading[1]),
            },
        };
        let radius = RobotModel::default().radius;
        for corner in [
            room.start.min,
            room.start.max,
            Vector2::new(room.start.min.x, room.start.max.y),
            Vector2::new(room.start.max.x, room.start.min.y),
        ] {
            if let Some(w) = room
                .walls
                .iter()
                .find(|w| super::connect::wall_distance(w, corner) < radius + w.thickness / 2.0)
            {
                return Err(self.err(
                    Some(start_span),
                    RoomErrorKind::BadStart(format!(
                        "puts the robot (radius {radius} m) into wall `{}` at ({}, {})",
                        w.name, corner.x, corner.y
                    )),
                ));
            }
        }
        for (d, door) in room.doors.iter().enumerate() {
            if !door_separates(&room, d, radius) {
                let span = raw.door.iter().find(|s| s.get_ref().name == door.name);
                return Err(self.err(
                    span.map(|s| s.span()),
                    RoomErrorKind::ClosesNothing(door.name.clone()),
                ));
            }
        }
        Ok(room)
    }
}
