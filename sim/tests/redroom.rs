//! The Red Room: room files and their errors, the spec, determinism, physics sanity (walls
//! and shut doors stop the robot, the endpoint stays within reach), the objects' rules, and
//! refused actions.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use proptest::prelude::*;
use skillbus_sim::redroom::{self, Noise, Pose, RedRoom, RedRoomOptions, Room, RoomErrorKind};
use skillbus_wire::msg::{Action, ActionSpace};
use skillbus_wire::{Env, EnvError};

fn task1() -> Room {
    redroom::builtin("task1").expect("task 1")
}

fn env(room: Room, noise: Noise) -> RedRoom {
    RedRoom::new(
        room,
        RedRoomOptions {
            noise,
            ..RedRoomOptions::default()
        },
    )
}

fn act(v: [f64; 5]) -> Action {
    Action::Continuous(v.to_vec())
}

// ---- rooms and their errors ----

const MINI: &str = r#"
name = "mini"
[[wall]]
name = "south"
from = [0.0, 0.0]
to = [4.0, 0.0]
[[wall]]
name = "east"
from = [4.0, 0.0]
to = [4.0, 3.0]
[[wall]]
name = "north"
from = [4.0, 3.0]
to = [0.0, 3.0]
[[wall]]
name = "west"
from = [0.0, 3.0]
to = [0.0, 0.0]
[[object]]
name = "button"
type = "button"
wall = "south"
at = 1.0
height = 0.8
goal = true
[start]
min = [1.0, 1.0]
max = [2.0, 2.0]
"#;

fn error(text: &str) -> (String, RoomErrorKind) {
    match Room::parse(text, "room.toml") {
        Ok(r) => panic!("parsed {}", r.name),
        Err(e) => (e.to_string(), e.kind),
    }
}

#[test]
fn builtin_rooms_parse_and_a_small_room_file_too() {
    assert_eq!(redroom::builtin_names(), ["task1", "task2"]);
    for name in ["task1", "task2", "1", "2"] {
        assert!(redroom::builtin(name).is_some(), "{name}");
    }
    let mini = Room::parse(MINI, "room.toml").expect("mini parses");
    assert_eq!(mini.objects.len(), 1);
    assert_eq!(mini.bit_names(), ["button"]);
}

#[test]
fn an_unknown_key_names_file_line_and_key() {
    let text = MINI.replace("height = 0.8\ngoal", "height = 0.8\ncolour = \"red\"\ngoal");
    let (msg, kind) = error(&text);
    assert!(matches!(kind, RoomErrorKind::Syntax(_)), "{kind:?}");
    assert!(msg.starts_with("room.toml:25:"), "{msg}");
    assert!(msg.contains("colour"), "{msg}");
}

#[test]
fn an_object_on_no_wall_is_an_error_at_its_table() {
    let (msg, kind) = error(&MINI.replace("wall = \"south\"\nat", "wall = \"floor\"\nat"));
    assert!(matches!(kind, RoomErrorKind::OnNoWall { .. }), "{kind:?}");
    assert!(msg.starts_with("room.toml:19:"), "{msg}");
    assert!(msg.contains("no wall `floor`"), "{msg}");
    let (msg, _) = error(&MINI.replace("at = 1.0", "at = 3.95"));
    assert!(msg.contains("does not fit on wall `south`"), "{msg}");
}

#[test]
fn overlapping_objects_are_an_error() {
    let text = format!(
        "{MINI}\n[[object]]\nname = \"other\"\ntype = \"switch\"\nwall = \"south\"\nat = 1.1\nheight = 0.8\n"
    );
    let (msg, kind) = error(&text);
    assert!(matches!(kind, RoomErrorKind::Overlap(..)), "{kind:?}");
    assert!(msg.contains("`button` and `other` overlap"), "{msg}");
    assert!(msg.starts_with("room.toml:3"), "{msg}");
}

#[test]
fn a_door_that_closes_nothing_is_an_error() {
    // A stub wall across part of the room: with the door shut the robot walks round it.
    let text = format!(
        "{MINI}\n[[wall]]\nname = \"stub\"\nfrom = [2.5, 0.0]\nto = [2.5, 1.5]\n\
         [[door]]\nname = \"door\"\nwall = \"stub\"\nfrom = 0.3\nto = 1.2\nopen_angle = 1.5\n"
    );
    let (msg, kind) = error(&text);
    assert_eq!(kind, RoomErrorKind::ClosesNothing("door".into()), "{msg}");
    assert!(msg.starts_with("room.toml:"), "{msg}");
    // Across the whole room, the same door separates two parts: accepted.
    let full = text.replace("to = [2.5, 1.5]", "to = [2.5, 3.0]");
    Room::parse(&full, "room.toml").expect("a door in a full partition is fine");
}

#[test]
fn rules_naming_unknown_bits_no_goal_and_bad_values_are_errors() {
    let (msg, _) = error(&MINI.replace("goal = true", "goal = true\nrequires = [\"lamp\"]"));
    assert!(msg.contains("requires `lamp`"), "{msg}");
    let (_, kind) = error(&MINI.replace("goal = true\n", ""));
    assert_eq!(kind, RoomErrorKind::NoGoal);
    let (msg, _) = error(&MINI.replace("height = 0.8", "height = -1.0"));
    assert!(msg.contains("height must be positive"), "{msg}");
    let (msg, _) = error(&MINI.replace("type = \"button\"", "type = \"knob\""));
    assert!(msg.contains("unknown object type `knob`"), "{msg}");
    let (msg, _) = error(&MINI.replace("min = [1.0, 1.0]", "min = [0.1, 1.0]"));
    assert!(msg.contains("into wall `west`"), "{msg}");
}

#[test]
fn load_reads_files_and_names_a_missing_one() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("mini.toml");
    std::fs::write(&path, MINI).expect("write");
    let p = path.to_string_lossy().into_owned();
    assert_eq!(redroom::load(&p).expect("loads").name, "mini");
    let err = redroom::load("/no/such/room.toml").expect_err("missing");
    assert!(err.to_string().starts_with("/no/such/room.toml: "), "{err}");
}

// ---- the spec ----

#[test]
fn spec_has_the_layout_the_abstraction_library_and_typed_features() {
    let e = env(task1(), Noise::default());
    let spec = e.spec();
    assert_eq!(spec.kind, "redroom");
    assert_eq!(spec.variables.len(), e.layout().dim());
    // 8 base variables, 4 bits (button, handle, switch, door), 4 features × 7.
    assert_eq!(spec.variables.len(), 8 + 4 + 4 * 7);
    let ActionSpace::Continuous { dims } = &spec.actions else {
        panic!("continuous");
    };
    assert_eq!(dims.len(), 5);
    let names: Vec<&str> = spec.abstractions.iter().map(|a| a.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "torso-button",
            "endpoint-button",
            "torso-handle",
            "endpoint-handle",
            "torso-switch",
            "endpoint-switch",
            "torso-entrance",
            "endpoint-entrance"
        ]
    );
    assert!(spec.abstractions.iter().all(|a| a.features.len() == 3));
    let g = spec.geometry.as_ref().expect("geometry");
    let kinds: Vec<&str> = g.features.iter().map(|f| f.kind.as_str()).collect();
    assert_eq!(kinds, ["button", "handle", "switch", "entrance"]);
    assert_eq!(g.bounds, Some([-0.05, -0.05, 6.05, 3.55]));
    let t2 = env(redroom::builtin("task2").expect("task 2"), Noise::default());
    let kinds2: Vec<&str> = t2
        .spec()
        .geometry
        .as_ref()
        .expect("g")
        .features
        .iter()
        .map(|f| f.kind.as_str())
        .collect();
    assert_eq!(kinds2, ["switch", "button", "handle", "button", "entrance"]);
}

// ---- determinism ----

fn episode(e: &mut RedRoom, seed: u64, steps: usize) -> Vec<Vec<f64>> {
    let mut out = vec![e.reset(Some(seed)).expect("reset").state];
    for k in 0..steps {
        let w = 0.08 * ((k / 40) as f64).sin();
        let t = e
            .step(&act([
                0.1 + w,
                0.1 - w,
                0.02,
                0.0,
                0.01 * ((k % 30) as f64 - 15.0).signum(),
            ]))
            .expect("step");
        let done = t.done();
        out.push(t.next_state);
        if done {
            break;
        }
    }
    out
}

#[test]
fn the_same_seed_gives_the_same_episode_to_the_bit_whatever_came_before() {
    let mut a = env(task1(), Noise::default());
    let mut b = env(task1(), Noise::default());
    let first = episode(&mut a, 7, 400);
    episode(&mut b, 3, 250);
    let again = episode(&mut b, 7, 400);
    assert_eq!(first.len(), again.len());
    for (x, y) in first.iter().zip(&again) {
        let bits = |s: &Vec<f64>| s.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(x), bits(y));
    }
    // Another seed starts elsewhere, and noise makes runs from one pose differ.
    assert_ne!(episode(&mut a, 8, 1)[0], first[0]);
    let pose = Pose {
        position: nalgebra::Vector2::new(2.0, 2.0),
        heading: 0.0,
    };
    let mut noisy = |seed| {
        a.reset_to(pose, seed);
        a.step(&act([0.2, 0.2, 0.0, 0.0, 0.0]))
            .expect("step")
            .next_state
    };
    assert_ne!(noisy(1), noisy(2));
}

// ---- physics sanity ----

/// Distance from the robot's centre to the nearest wall centre line.
fn clearance(room: &Room, p: nalgebra::Vector2<f64>) -> f64 {
    room.walls
        .iter()
        .map(|w| {
            let d = w.to - w.from;
            let s = ((p - w.from).dot(&d) / d.norm_squared()).clamp(0.0, 1.0);
            (p - (w.from + d * s)).norm() - w.thickness / 2.0
        })
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn driving_flat_out_into_a_wall_and_into_the_shut_door_stops_the_robot() {
    let room = task1();
    let mut e = env(room.clone(), Noise::none());
    // Into the south wall, facing it.
    e.reset_to(
        Pose {
            position: nalgebra::Vector2::new(2.0, 1.0),
            heading: -std::f64::consts::FRAC_PI_2,
        },
        0,
    );
    for _ in 0..300 {
        e.step(&act([0.2, 0.2, 0.0, 0.0, 0.0])).expect("step");
        let p = e.world().pose().position;
        assert!(clearance(&room, p) > 0.25 - 0.01, "into the wall at {p:?}");
    }
    // Into the shut door (the gap is y ∈ [2.2, 3.1] of the partition at x = 4.5).
    e.reset_to(
        Pose {
            position: nalgebra::Vector2::new(3.6, 2.65),
            heading: 0.0,
        },
        0,
    );
    for _ in 0..300 {
        e.step(&act([0.2, 0.2, 0.0, 0.0, 0.0])).expect("step");
        let x = e.world().pose().position.x;
        assert!(x < 4.5 - 0.04 - 0.25 + 0.01, "through the door: x = {x}");
    }
    assert!(!e.bits()[3], "the door stayed shut");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// Whatever the commands, the robot stays in the main room while the door is shut, clear
    /// of every wall, and the endpoint within its reach limits.
    #[test]
    fn random_commands_never_pass_walls_or_leave_the_reach(
        seed in 0u64..1000,
        commands in proptest::collection::vec(
            (-0.2f64..=0.2, -0.2f64..=0.2, -0.1f64..=0.1, -0.1f64..=0.1, -0.1f64..=0.1), 1..40)
    ) {
        let room = task1();
        let mut e = env(room.clone(), Noise::default());
        e.reset(Some(seed)).expect("reset");
        let model = e.options().robot;
        for (k, c) in commands.iter().cycle().take(600).enumerate() {
            let t = e.step(&act([c.0, c.1, c.2, c.3, c.4])).expect("step");
            let pose = e.world().pose();
            prop_assert!(clearance(&room, pose.position) > model.radius - 0.02,
                "step {}: robot at {:?}", k, pose.position);
            prop_assert!(pose.position.x < 4.5, "through the shut door");
            let ee = e.world().endpoint();
            for i in 0..3 {
                prop_assert!(ee[i] >= model.reach_min[i] - 1e-9 && ee[i] <= model.reach_max[i] + 1e-9);
            }
            // The room's bits change only by the rules: the handle never before the button,
            // the door only with the handle, and the switch is out of reach.
            let bits = e.bits();
            prop_assert!(!bits[1] || bits[0] || t.state[8 + 1] > 0.5);
            prop_assert_eq!(bits[3], bits[1]);
            prop_assert!(!bits[2]);
        }
    }
}

#[test]
fn each_object_changes_only_by_its_own_motion() {
    use skillbus_sim::redroom::rules::{ACTUATION_SPEED, actuating};
    let room = task1();
    let button = &room.objects[0];
    let handle = &room.objects[1];
    let dt = 0.1;
    let into_wall = -button.normal * (2.0 * ACTUATION_SPEED * dt);
    let push = nalgebra::Vector3::new(into_wall.x, into_wall.y, 0.0);
    let down = nalgebra::Vector3::new(0.0, 0.0, -2.0 * ACTUATION_SPEED * dt);
    assert!(actuating(button, push, dt));
    assert!(!actuating(button, down, dt));
    assert!(!actuating(button, -push, dt));
    assert!(actuating(handle, down, dt));
    assert!(!actuating(handle, -down, dt));

    use skillbus_sim::redroom::rules::{Outcome, actuate};
    let mut bits = vec![false; 4];
    // The handle before the button: ignored; the door stays shut.
    assert_eq!(actuate(&room, &mut bits, 1), Outcome::Ignored);
    assert_eq!(bits, [false; 4]);
    // The button toggles; the handle then sets itself and opens the door, once.
    assert_eq!(actuate(&room, &mut bits, 0), Outcome::Changed(true));
    assert_eq!(actuate(&room, &mut bits, 1), Outcome::Changed(true));
    assert_eq!(bits, [true, true, false, true]);
    assert_eq!(actuate(&room, &mut bits, 1), Outcome::Ignored);
    assert_eq!(actuate(&room, &mut bits, 0), Outcome::Changed(false));
    assert_eq!(actuate(&room, &mut bits, 2), Outcome::Changed(true));
}

// ---- refused actions ----

#[test]
fn bad_actions_are_refused_with_a_reason_and_change_nothing() {
    let mut e = env(task1(), Noise::default());
    let mut fresh = env(task1(), Noise::default());
    e.reset(Some(5)).expect("reset");
    fresh.reset(Some(5)).expect("reset");
    let bad = [
        (
            act([0.3, 0.0, 0.0, 0.0, 0.0]),
            "wheel.left = 0.3 is outside",
        ),
        (act([0.0, 0.0, 0.0, f64::NAN, 0.0]), "non-finite"),
        (Action::Continuous(vec![0.0; 4]), "4 components, expected 5"),
        (Action::Discrete(1), "discrete action"),
    ];
    for (action, why) in bad {
        match e.step(&action) {
            Err(EnvError::InvalidAction(msg)) => assert!(msg.contains(why), "{msg}"),
            other => panic!("{action:?}: {other:?}"),
        }
    }
    let good = act([0.1, 0.2, 0.05, 0.0, 0.0]);
    assert_eq!(
        e.step(&good).expect("step").next_state,
        fresh.step(&good).expect("step").next_state
    );
}
