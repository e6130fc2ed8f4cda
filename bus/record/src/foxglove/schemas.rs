//! The JSON Schemas of the derived channels, built from small parts so each is
//! self-contained (no `$ref`, which Lichtblick does not follow) and titled with its schema
//! name (Foxglove's panels pick their messages by that name). Every property is required, as
//! the recorder writes them all.

use serde_json::{Map, Value, json};

/// A derived channel's schema: its name (also the schema's `title`) and how to build it.
#[derive(Debug, Clone, Copy)]
pub struct Schema {
    pub name: &'static str,
    pub build: fn() -> Value,
}

impl Schema {
    /// The schema as the bytes stored in the recording.
    pub fn bytes(&self) -> Vec<u8> {
        (self.build)().to_string().into_bytes()
    }
}

pub const SCENE_UPDATE: Schema = Schema {
    name: "foxglove.SceneUpdate",
    build: scene_update,
};

pub const LOG: Schema = Schema {
    name: "foxglove.Log",
    build: log,
};

pub const EPISODE_STAT: Schema = Schema {
    name: "skillbus.EpisodeStat",
    build: episode_stat,
};

pub const LIVELINESS: Schema = Schema {
    name: "skillbus.Liveliness",
    build: liveliness,
};

fn object(title: Option<&str>, props: &[(&str, Value)]) -> Value {
    let mut properties = Map::new();
    for (k, v) in props {
        properties.insert((*k).to_owned(), v.clone());
    }
    let mut o = json!({
        "type": "object",
        "properties": properties,
        "required": props.iter().map(|(k, _)| *k).collect::<Vec<_>>(),
    });
    if let Some(t) = title {
        o["title"] = json!(t);
        o["$schema"] = json!("https://json-schema.org/draft/2020-12/schema");
    }
    o
}

fn number() -> Value {
    json!({"type": "number"})
}

fn integer() -> Value {
    json!({"type": "integer", "minimum": 0})
}

fn string() -> Value {
    json!({"type": "string"})
}

fn boolean() -> Value {
    json!({"type": "boolean"})
}

fn array(items: Value) -> Value {
    json!({"type": "array", "items": items})
}

fn time() -> Value {
    object(None, &[("sec", integer()), ("nsec", integer())])
}

fn xyz() -> Value {
    object(None, &[("x", number()), ("y", number()), ("z", number())])
}

fn pose() -> Value {
    object(
        None,
        &[
            ("position", xyz()),
            (
                "orientation",
                object(
                    None,
                    &[
                        ("x", number()),
                        ("y", number()),
                        ("z", number()),
                        ("w", number()),
                    ],
                ),
            ),
        ],
    )
}

fn color() -> Value {
    object(
        None,
        &[
            ("r", number()),
            ("g", number()),
            ("b", number()),
            ("a", number()),
        ],
    )
}

fn sized() -> Value {
    object(
        None,
        &[("pose", pose()), ("size", xyz()), ("color", color())],
    )
}

fn line() -> Value {
    object(
        None,
        &[
            (
                "type",
                json!({"type": "integer", "enum": [0, 1, 2], "description": "0 line strip, 1 line loop, 2 line list"}),
            ),
            ("pose", pose()),
            ("thickness", number()),
            ("scale_invariant", boolean()),
            ("points", array(xyz())),
            ("color", color()),
            ("colors", array(color())),
            ("indices", array(integer())),
        ],
    )
}

fn arrow() -> Value {
    object(
        None,
        &[
            ("pose", pose()),
            ("shaft_length", number()),
            ("shaft_diameter", number()),
            ("head_length", number()),
            ("head_diameter", number()),
            ("color", color()),
        ],
    )
}

fn text() -> Value {
    object(
        None,
        &[
            ("pose", pose()),
            ("billboard", boolean()),
            ("font_size", number()),
            ("scale_invariant", boolean()),
            ("color", color()),
            ("text", string()),
        ],
    )
}

/// The primitive kinds the recorder never writes: arrays that stay empty.
fn unused() -> Value {
    json!({"type": "array", "maxItems": 0})
}

fn entity() -> Value {
    object(
        None,
        &[
            ("timestamp", time()),
            ("frame_id", string()),
            ("id", string()),
            ("lifetime", time()),
            ("frame_locked", boolean()),
            (
                "metadata",
                array(object(None, &[("key", string()), ("value", string())])),
            ),
            ("arrows", array(arrow())),
            ("cubes", array(sized())),
            ("spheres", array(sized())),
            ("cylinders", unused()),
            ("lines", array(line())),
            ("triangles", unused()),
            ("texts", array(text())),
            ("models", unused()),
        ],
    )
}

fn scene_update() -> Value {
    let deletion = object(
        None,
        &[
            ("timestamp", time()),
            (
                "type",
                json!({"type": "integer", "enum": [0, 1], "description": "0 matching id, 1 all"}),
            ),
            ("id", string()),
        ],
    );
    object(
        Some(SCENE_UPDATE.name),
        &[
            ("deletions", array(deletion)),
            ("entities", array(entity())),
        ],
    )
}

fn log() -> Value {
    object(
        Some(LOG.name),
        &[
            ("timestamp", time()),
            (
                "level",
                json!({"type": "integer", "enum": [0, 1, 2, 3, 4, 5], "description": "0 unknown, 1 debug, 2 info, 3 warning, 4 error, 5 fatal"}),
            ),
            ("message", string()),
            ("name", string()),
            ("file", string()),
            ("line", integer()),
        ],
    )
}

fn episode_stat() -> Value {
    object(
        Some(EPISODE_STAT.name),
        &[
            ("timestamp", time()),
            ("agent", string()),
            ("run", integer()),
            ("episode", integer()),
            ("ret", number()),
            ("steps", integer()),
            (
                "options_used",
                array(object(None, &[("skill", string()), ("count", integer())])),
            ),
        ],
    )
}

fn liveliness() -> Value {
    object(
        Some(LIVELINESS.name),
        &[
            ("key", string()),
            (
                "event",
                json!({"type": "string", "enum": ["join", "leave"]}),
            ),
        ],
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn has_ref(v: &Value) -> bool {
        match v {
            Value::Object(m) => m.contains_key("$ref") || m.values().any(has_ref),
            Value::Array(a) => a.iter().any(has_ref),
            _ => false,
        }
    }

    #[test]
    fn every_schema_is_titled_with_its_name_and_self_contained() {
        for s in [SCENE_UPDATE, LOG, EPISODE_STAT, LIVELINESS] {
            let v = (s.build)();
            assert_eq!(v["title"], s.name);
            assert!(!has_ref(&v), "{}", s.name);
            let parsed: Value = serde_json::from_slice(&s.bytes()).unwrap_or_default();
            assert_eq!(parsed, v);
        }
        assert!(
            has_ref(&json!({"a": [{"$ref": "#/x"}]})),
            "the check can fail"
        );
    }
}
