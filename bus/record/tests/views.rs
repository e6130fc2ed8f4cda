//! The Foxglove views of real environments' transitions: every message they make matches its
//! own JSON Schema (checked by a small validator that is shown to fail), the scene follows the
//! agent to its last state at the rate asked, the world holds the environment's geometry, and
//! undecodable messages are logged once per channel.
#![allow(clippy::unwrap_used)]

use serde_json::Value;
use skillbus_bus::codec;
use skillbus_bus::msg::{Action, EnvSpec, EpisodeStat, Message, Transition};
use skillbus_record::foxglove::{Derived, LOG_TOPIC, ViewConfig, Views};
use skillbus_sim::pinball::{Pinball, PinballConfig, PinballOptions};
use skillbus_sim::redroom::{self, RedRoom, RedRoomOptions};
use skillbus_wire::Env;

/// Why `v` does not match `schema` (the subset of JSON Schema the views' schemas use).
fn violation(schema: &Value, v: &Value, at: &str) -> Option<String> {
    let ty = schema["type"].as_str().unwrap_or("");
    let ok = match ty {
        "object" => v.is_object(),
        "array" => v.is_array(),
        "number" => v.is_number(),
        "integer" => v.is_u64() || v.is_i64(),
        "string" => v.is_string(),
        "boolean" => v.is_boolean(),
        _ => return Some(format!("{at}: schema type {ty:?} unknown")),
    };
    if !ok {
        return Some(format!("{at}: {v} is not {ty}"));
    }
    if let Some(allowed) = schema["enum"].as_array()
        && !allowed.contains(v)
    {
        return Some(format!("{at}: {v} not in {allowed:?}"));
    }
    if let (Some(min), Some(x)) = (schema["minimum"].as_f64(), v.as_f64())
        && x < min
    {
        return Some(format!("{at}: {x} < {min}"));
    }
    if let Some(o) = v.as_object() {
        for r in schema["required"].as_array().into_iter().flatten() {
            let key = r.as_str().unwrap();
            if !o.contains_key(key) {
                return Some(format!("{at}: {key} missing"));
            }
        }
        for (k, x) in o {
            let Some(s) = schema["properties"].get(k) else {
                return Some(format!("{at}: {k} not in the schema"));
            };
            if let Some(e) = violation(s, x, &format!("{at}.{k}")) {
                return Some(e);
            }
        }
    }
    if let Some(a) = v.as_array() {
        if let Some(max) = schema["maxItems"].as_u64()
            && a.len() as u64 > max
        {
            return Some(format!("{at}: more than {max} items"));
        }
        for (i, x) in a.iter().enumerate() {
            if let Some(e) = violation(&schema["items"], x, &format!("{at}[{i}]")) {
                return Some(e);
            }
        }
    }
    None
}

fn check(d: &Derived) -> Value {
    let v: Value = serde_json::from_slice(&d.json).unwrap();
    let schema = (d.schema.build)();
    assert_eq!(violation(&schema, &v, d.schema.name), None, "{}", d.topic);
    v
}

#[test]
fn the_validator_fails_on_what_it_must_refuse() {
    let schema = (skillbus_record::foxglove::schemas::LOG.build)();
    let good = serde_json::json!({"timestamp": {"sec": 1, "nsec": 2}, "level": 2,
        "message": "m", "name": "n", "file": "", "line": 0});
    assert_eq!(violation(&schema, &good, "log"), None);
    for (field, bad) in [
        ("level", serde_json::json!(9)),
        ("line", serde_json::json!(-1)),
        ("message", serde_json::json!(3)),
        ("extra", serde_json::json!(1)),
    ] {
        let mut v = good.clone();
        v[field] = bad;
        assert!(violation(&schema, &v, "log").is_some(), "{field}");
    }
    let mut v = good.clone();
    v.as_object_mut().unwrap().remove("timestamp");
    assert!(violation(&schema, &v, "log").is_some());
}

/// One episode of `env` with a fixed action sequence, as transitions.
fn episode(env: &mut dyn Env, actions: &[Action], steps: usize) -> Vec<Transition> {
    env.reset(Some(3)).unwrap();
    let mut out = Vec::new();
    for k in 0..steps {
        let t = env.step(&actions[k % actions.len()]).unwrap();
        let done = t.done();
        out.push(t);
        if done {
            break;
        }
    }
    out
}

fn feed(views: &mut Views, env: &str, ts: &[Transition], t0: u64, dt: u64) -> Vec<Derived> {
    let topic = format!("sim/{env}/transitions");
    let schema = Transition::schema_id();
    let mut out = Vec::new();
    for (k, t) in ts.iter().enumerate() {
        let bytes = codec::encode(t).unwrap();
        let (d, wanted) = views.message(&topic, Some(&schema), &bytes, t0 + k as u64 * dt);
        assert_eq!(wanted, None);
        out.extend(d);
    }
    out
}

#[test]
fn a_pinball_episode_is_drawn_at_the_rate_asked_and_ends_where_the_ball_is() {
    let mut env = Pinball::new(
        PinballConfig::resolve("simple").unwrap(),
        PinballOptions {
            max_steps: Some(400),
            ..PinballOptions::default()
        },
    );
    let spec: EnvSpec = env.spec().clone();
    let actions: Vec<Action> = [1u32, 1, 3, 0, 2, 4].map(Action::Discrete).to_vec();
    let ts = episode(&mut env, &actions, 400);
    assert_eq!(ts.len(), 400);
    let mut views = Views::new(ViewConfig::default());

    // First sight: the spec is wanted and nothing is drawn until it comes.
    let bytes = codec::encode(&ts[0]).unwrap();
    let schema = Transition::schema_id();
    let (d, wanted) = views.message("sim/pinball/transitions", Some(&schema), &bytes, 0);
    assert!(d.is_empty());
    assert_eq!(wanted.as_deref(), Some("pinball"));
    let d = views.spec("pinball", Ok(&spec), 1);
    let topics: Vec<&str> = d.iter().map(|x| x.topic.as_str()).collect();
    assert_eq!(topics, [LOG_TOPIC, "/scene/pinball/world"]);
    let world = check(&d[1]);
    let entity = &world["entities"][0];
    assert_eq!(entity["id"], "world");
    // The frame and every obstacle as a loop; the target as a disc.
    let polygons = spec.geometry.as_ref().unwrap().polygons.len();
    assert_eq!(entity["lines"].as_array().unwrap().len(), polygons + 1);
    assert_eq!(entity["spheres"].as_array().unwrap().len(), 1);

    // The rest of the episode, 1 ms apart: 400 ms at 30 scenes a second, plus the last step.
    let d = feed(&mut views, "pinball", &ts[1..], 1_000_000, 1_000_000);
    let scenes: Vec<Value> = d
        .iter()
        .filter(|x| x.topic == "/scene/pinball")
        .map(check)
        .collect();
    assert!((12..=15).contains(&scenes.len()), "{}", scenes.len());
    let last = scenes.last().unwrap();
    let ball = &last["entities"][0]["spheres"][0]["pose"]["position"];
    let end = &ts.last().unwrap().next_state;
    assert_eq!(ball["x"].as_f64().unwrap(), end[0]);
    assert_eq!(ball["y"].as_f64().unwrap(), end[1]);
    let trail = last["entities"][1]["lines"][0]["points"]
        .as_array()
        .unwrap();
    assert!(trail.len() > 5 && trail.len() <= 101, "{}", trail.len());
    assert_eq!(trail.last().unwrap()["x"].as_f64().unwrap(), end[0]);
    assert_eq!(last["entities"][0]["timestamp"]["nsec"], 399_000_000);

    // Every transition drawn when asked so.
    let mut every = Views::new(ViewConfig {
        scene_interval_ns: 0,
    });
    every.message("sim/pinball/transitions", Some(&schema), &bytes, 0);
    every.spec("pinball", Ok(&spec), 0);
    let d = feed(&mut every, "pinball", &ts[1..], 1, 1);
    assert_eq!(
        d.iter().filter(|x| x.topic == "/scene/pinball").count(),
        ts.len() - 1
    );
}

#[test]
fn the_red_room_world_has_its_features_and_the_robot_its_heading() {
    let mut env = RedRoom::new(redroom::load("1").unwrap(), RedRoomOptions::default());
    let spec = env.spec().clone();
    let features = spec.geometry.as_ref().unwrap().features.len();
    let forward = Action::Continuous(vec![0.15, 0.2, 0.0, 0.0, 0.0]);
    let ts = episode(&mut env, std::slice::from_ref(&forward), 30);
    let mut views = Views::new(ViewConfig::default());
    let bytes = codec::encode(&ts[0]).unwrap();
    let schema = Transition::schema_id();
    views.message("sim/redroom/transitions", Some(&schema), &bytes, 0);
    let d = views.spec("redroom", Ok(&spec), 0);
    let world = check(&d[1]);
    assert_eq!(
        world["entities"][0]["cubes"].as_array().unwrap().len(),
        features
    );
    assert!(
        world["entities"][0]["texts"]
            .as_array()
            .unwrap()
            .iter()
            .any(|t| t["text"].as_str().unwrap().contains("(button)")),
        "{world}"
    );
    let d = feed(&mut views, "redroom", &ts[1..], 100_000_000, 100_000_000);
    let scene = check(
        d.iter()
            .rev()
            .find(|x| x.topic == "/scene/redroom")
            .unwrap(),
    );
    let arrow = &scene["entities"][0]["arrows"][0]["pose"]["orientation"];
    let heading = ts.last().unwrap().next_state[2];
    assert!((arrow["z"].as_f64().unwrap() - (heading / 2.0).sin()).abs() < 1e-12);
}

#[test]
fn statistics_become_json_and_garbage_is_logged_once_per_channel() {
    let mut views = Views::new(ViewConfig::default());
    let stat = EpisodeStat {
        interrupted: 0,
        agent: "chaining".into(),
        run: 0,
        episode: 7,
        ret: -123.5,
        steps: 130,
        options_used: vec![("chaining-o1".into(), 4)],
    };
    let (d, _) = views.message(
        "metrics/chaining/episodes",
        Some(&EpisodeStat::schema_id()),
        &codec::encode(&stat).unwrap(),
        5_000_000_123,
    );
    assert_eq!(d[0].topic, "/metrics/chaining/episodes");
    let v = check(&d[0]);
    assert_eq!(v["ret"], -123.5);
    assert_eq!(v["timestamp"]["sec"], 5);
    assert_eq!(v["timestamp"]["nsec"], 123);
    assert_eq!(v["options_used"][0]["skill"], "chaining-o1");

    let schema = Transition::schema_id();
    let (d, wanted) = views.message("sim/x/transitions", Some(&schema), b"\xff\x00", 1);
    assert_eq!(wanted, None);
    assert_eq!(d.len(), 1);
    assert_eq!(d[0].topic, LOG_TOPIC);
    assert_eq!(check(&d[0])["level"], 3);
    let (d, _) = views.message("sim/x/transitions", Some(&schema), b"\xff", 2);
    assert!(d.is_empty());
    // Another key is no business of the views.
    let (d, wanted) = views.message("skills/a", Some("skillbus.SkillDef/v1"), b"\xff", 3);
    assert!(d.is_empty() && wanted.is_none());
}

#[test]
fn a_spec_that_cannot_be_had_is_asked_again_later() {
    let mut env = Pinball::new(
        PinballConfig::resolve("simple").unwrap(),
        PinballOptions::default(),
    );
    let ts = episode(&mut env, &[Action::Discrete(0)], 3);
    let mut views = Views::new(ViewConfig::default());
    let schema = Transition::schema_id();
    let bytes = codec::encode(&ts[1]).unwrap();
    let (_, wanted) = views.message("sim/p/transitions", Some(&schema), &bytes, 0);
    assert_eq!(wanted.as_deref(), Some("p"));
    let d = views.spec("p", Err("no responder".into()), 0);
    assert_eq!(check(&d[0])["level"], 3);
    let (_, wanted) = views.message("sim/p/transitions", Some(&schema), &bytes, 5_000_000_000);
    assert_eq!(wanted, None);
    let (_, wanted) = views.message("sim/p/transitions", Some(&schema), &bytes, 10_000_000_000);
    assert_eq!(wanted.as_deref(), Some("p"));
}
