//! The Continuous Playroom through the `Env` trait: determinism, layouts, every rule by hand, a
//! hand-written optimal episode, the 13 actions, and the 17 abstractions and 120 task features
//! resolved by the learning core.

// A test crate: failing loudly is the point.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use skillbus_learn::AbstractionMap;
use skillbus_sim::playroom::features::task_feature_values;
use skillbus_sim::playroom::layout::is_valid_layout;
use skillbus_sim::playroom::state::{LIGHT, MUSIC};
use skillbus_sim::playroom::{
    Direction, Effector, Event, NUM_ACTIONS, Object, OptionTarget, PlayAction, Playroom,
    PlayroomOptions, Room, SQUEAK_REWARD, STATE_DIM, scripted_action,
};
use skillbus_wire::msg::{Action, ActionSpace, Transition};
use skillbus_wire::{Env, EnvError};

fn env() -> Playroom {
    Playroom::new(PlayroomOptions::default())
}

fn step(p: &mut Playroom, a: PlayAction) -> Transition {
    p.step(&Action::Discrete(a.index())).unwrap()
}

fn mv(e: Effector, d: Direction) -> PlayAction {
    PlayAction::Move(e, d)
}

/// Objects placed off the 0.05 lattice of the effectors (by 0.01), so "over" never depends on
/// rounding: red (0.8, 0.2), green (0.5, 0.29), switch (0.5, 0.71), bell (0.8, 0.81),
/// ball (0.29, 0.3), monkey (0.2, 0.8). Eye and hand start at (0.5, 0.5), marker at (0.8, 0.5).
fn fixed_room() -> Room {
    Room {
        effectors: [[0.5, 0.5], [0.8, 0.5], [0.5, 0.5]],
        objects: [
            [0.8, 0.2],
            [0.5, 0.29],
            [0.5, 0.71],
            [0.8, 0.81],
            [0.29, 0.3],
            [0.2, 0.8],
        ],
        light: false,
        music: false,
    }
}

/// `fixed_room` with the given effector positions and flags.
fn room_with(eye: [f64; 2], marker: [f64; 2], hand: [f64; 2], light: bool, music: bool) -> Room {
    Room {
        effectors: [eye, marker, hand],
        light,
        music,
        ..fixed_room()
    }
}

/// Interacts once in `room` and returns what happened and the room after.
fn interact(room: Room) -> (Transition, Event, Room) {
    let mut p = env();
    p.reset_to(room);
    let tr = step(&mut p, PlayAction::Interact);
    (tr, p.last_event().unwrap(), *p.room())
}

const RED: [f64; 2] = [0.8, 0.2];
const GREEN: [f64; 2] = [0.5, 0.29];
const SWITCH: [f64; 2] = [0.5, 0.71];
const BELL: [f64; 2] = [0.8, 0.81];
const BALL: [f64; 2] = [0.29, 0.3];
const NOWHERE: [f64; 2] = [0.05, 0.5];

#[test]
fn same_seed_same_episode() {
    let run = |seed: u64| {
        let mut p = Playroom::new(PlayroomOptions {
            seed,
            max_steps: None,
        });
        let mut rng = ChaCha8Rng::seed_from_u64(99);
        let mut states = vec![p.reset(None).unwrap().state];
        for _ in 0..300 {
            let a = rng.random_range(0..NUM_ACTIONS as u32);
            states.push(p.step(&Action::Discrete(a)).unwrap().next_state);
        }
        states.push(p.reset(None).unwrap().state);
        states
    };
    assert_eq!(run(5), run(5));
    assert_ne!(run(5)[0], run(6)[0]);
    // A reset with a seed depends on that seed alone, and the first unseeded reset uses the
    // options' seed.
    let mut a = env();
    let mut b = env();
    b.reset(None).unwrap();
    b.step(&Action::Discrete(0)).unwrap();
    assert_eq!(
        a.reset(Some(42)).unwrap().state,
        b.reset(Some(42)).unwrap().state
    );
    let first = Playroom::new(PlayroomOptions {
        seed: 7,
        max_steps: None,
    })
    .reset(None)
    .unwrap();
    assert_eq!(first.state, env().reset(Some(7)).unwrap().state);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn layouts_never_overlap(seed in any::<u64>()) {
        let mut p = env();
        let state = p.reset(Some(seed)).unwrap().state;
        let room = Room::from_state(&state).unwrap();
        prop_assert!(is_valid_layout(&room.objects), "{:?}", room.objects);
        prop_assert!(room.effectors.iter().flatten().all(|v| (0.0..=1.0).contains(v)));
        prop_assert!(!room.light && !room.music);
    }

    #[test]
    fn random_steps_keep_the_state_in_the_room(seed in any::<u64>(), actions in proptest::collection::vec(0u32..13, 1..200)) {
        let mut p = env();
        let start = Room::from_state(&p.reset(Some(seed)).unwrap().state).unwrap();
        for a in actions {
            let tr = match p.step(&Action::Discrete(a)) {
                Ok(tr) => tr,
                Err(EnvError::EpisodeOver { .. }) => break,
                Err(e) => return Err(TestCaseError::fail(e.to_string())),
            };
            let room = Room::from_state(&tr.next_state).unwrap();
            prop_assert!(room.effectors.iter().flatten().all(|v| (0.0..=1.0).contains(v)));
            prop_assert_eq!(room.objects, start.objects);
            prop_assert!([0.0, 1.0].contains(&tr.next_state[LIGHT]));
            prop_assert!([0.0, 1.0].contains(&tr.next_state[MUSIC]));
            prop_assert_eq!(tr.reward, if tr.terminal { SQUEAK_REWARD } else { -1.0 });
        }
    }
}

#[test]
fn the_light_switch_toggles_the_light_even_in_the_dark() {
    let (tr, event, room) = interact(room_with(SWITCH, NOWHERE, SWITCH, false, false));
    assert_eq!((event, room.light, tr.reward), (Event::LightOn, true, -1.0));
    assert_eq!((tr.state[LIGHT], tr.next_state[LIGHT]), (0.0, 1.0));
    let (_, event, room) = interact(room);
    assert_eq!((event, room.light), (Event::LightOff, false));
    // The eye alone, or the eye and the hand over different objects, do nothing.
    let (_, event, room) = interact(room_with(SWITCH, NOWHERE, NOWHERE, false, false));
    assert_eq!((event, room.light), (Event::NothingThere, false));
    let (_, event, _) = interact(room_with(SWITCH, NOWHERE, GREEN, true, false));
    assert_eq!(event, Event::NothingThere);
}

#[test]
fn green_turns_the_music_on_and_red_off_only_with_the_light_on() {
    let (_, event, room) = interact(room_with(GREEN, NOWHERE, GREEN, true, false));
    assert_eq!((event, room.music), (Event::MusicOn, true));
    let (_, event, room) = interact(room);
    assert_eq!((event, room.music), (Event::MusicOn, true));
    let (_, event, room) = interact(room_with(RED, NOWHERE, RED, true, true));
    assert_eq!((event, room.music), (Event::MusicOff, false));
    // In the dark both are refused and nothing changes.
    let (_, event, room) = interact(room_with(GREEN, NOWHERE, GREEN, false, false));
    assert_eq!(
        (event, room.music),
        (Event::Dark(Object::GreenButton), false)
    );
    let (_, event, room) = interact(room_with(RED, NOWHERE, RED, false, true));
    assert_eq!((event, room.music), (Event::Dark(Object::RedButton), true));
}

#[test]
fn the_ball_hits_the_bell_only_with_the_marker_over_it() {
    let (tr, event, _) = interact(room_with(BALL, BELL, BALL, true, false));
    assert_eq!(
        (event, tr.reward, tr.terminal),
        (Event::BellRang, -1.0, false)
    );
    let (_, event, _) = interact(room_with(BALL, NOWHERE, BALL, true, true));
    assert_eq!(event, Event::NoEffect(Object::Ball));
    // The bell itself does nothing.
    let (_, event, _) = interact(room_with(BELL, BELL, BELL, true, true));
    assert_eq!(event, Event::NoEffect(Object::Bell));
}

#[test]
fn the_monkey_squeaks_only_with_light_and_music_on() {
    let (tr, event, _) = interact(room_with(BALL, BELL, BALL, true, true));
    assert_eq!(event, Event::MonkeySqueaked);
    assert_eq!(
        (tr.reward, tr.terminal, tr.truncated),
        (SQUEAK_REWARD, true, false)
    );
    for (light, music) in [(true, false), (false, true), (false, false)] {
        let (tr, event, _) = interact(room_with(BALL, BELL, BALL, light, music));
        assert_eq!((tr.reward, tr.terminal), (-1.0, false), "{light} {music}");
        assert_ne!(event, Event::MonkeySqueaked);
    }
    // The squeak ends the episode.
    let mut p = env();
    p.reset_to(room_with(BALL, BELL, BALL, true, true));
    assert!(step(&mut p, PlayAction::Interact).done());
    assert!(matches!(
        p.step(&Action::Discrete(0)),
        Err(EnvError::EpisodeOver { .. })
    ));
}

#[test]
fn effectors_are_clamped_to_the_room() {
    let mut p = env();
    p.reset_to(room_with([0.02, 0.98], [1.0, 0.0], NOWHERE, false, false));
    for _ in 0..3 {
        step(&mut p, mv(Effector::Eye, Direction::MinusX));
        step(&mut p, mv(Effector::Eye, Direction::PlusY));
        step(&mut p, mv(Effector::Marker, Direction::PlusX));
        step(&mut p, mv(Effector::Marker, Direction::MinusY));
    }
    assert_eq!(p.room().effector(Effector::Eye), [0.0, 1.0]);
    assert_eq!(p.room().effector(Effector::Marker), [1.0, 0.0]);
    let tr = step(&mut p, mv(Effector::Hand, Direction::PlusX));
    assert!((tr.next_state[4] - 0.1).abs() < 1e-12);
    assert_eq!(tr.next_state[5], 0.5);
}

#[test]
fn a_hand_written_optimal_episode_gets_the_squeak() {
    use Direction::{MinusX, MinusY, PlusY};
    use Effector::{Eye, Hand, Marker};
    // Shortest moves per leg: eye and hand up 4 to the switch, down 8 to the green button, left
    // 4 to the ball; the marker up 6 to the bell; three interactions. 41 steps.
    let mut plan = Vec::new();
    let mut push = |a: PlayAction, n: usize| plan.extend(std::iter::repeat_n(a, n));
    for (d, n) in [(PlusY, 4), (MinusY, 8)] {
        push(mv(Eye, d), n);
        push(mv(Hand, d), n);
        push(PlayAction::Interact, 1);
    }
    push(mv(Marker, PlusY), 6);
    push(mv(Eye, MinusX), 4);
    push(mv(Hand, MinusX), 4);
    push(PlayAction::Interact, 1);
    assert_eq!(plan.len(), 41);
    let mut p = env();
    p.reset_to(fixed_room());
    let mut ret = 0.0;
    let mut events = Vec::new();
    for (i, &a) in plan.iter().enumerate() {
        let tr = step(&mut p, a);
        ret += tr.reward;
        events.extend(p.last_event().filter(|e| *e != Event::Moved));
        assert_eq!(tr.terminal, i == plan.len() - 1, "step {i}");
        if tr.terminal {
            assert_eq!(tr.reward, SQUEAK_REWARD);
        }
    }
    assert_eq!(
        events,
        [Event::LightOn, Event::MusicOn, Event::MonkeySqueaked]
    );
    assert_eq!(ret, SQUEAK_REWARD - 40.0);
    // The scripted policy finds the same 41 steps.
    let mut room = fixed_room();
    let mut n = 0;
    let mut q = env();
    q.reset_to(room);
    loop {
        n += 1;
        let tr = step(&mut q, scripted_action(&room));
        room = *q.room();
        if tr.terminal || n > 100 {
            break;
        }
    }
    assert_eq!(n, 41);
}

#[test]
fn the_scripted_policy_solves_random_layouts() {
    let mut p = env();
    for seed in 0..30 {
        p.reset(Some(seed)).unwrap();
        let mut last = None;
        for _ in 0..400 {
            let a = scripted_action(p.room());
            let tr = step(&mut p, a);
            if tr.done() {
                last = Some(tr);
                break;
            }
        }
        let last = last.unwrap_or_else(|| panic!("seed {seed} not solved in 400 steps"));
        assert_eq!((last.reward, last.terminal), (SQUEAK_REWARD, true));
    }
}

#[test]
fn thirteen_actions_and_twenty_variables() {
    let p = env();
    let ActionSpace::Discrete { names } = &p.spec().actions else {
        panic!("discrete actions expected");
    };
    assert_eq!(names.len(), 13);
    assert_eq!(names[0], "eye+x");
    assert_eq!(names[12], "interact");
    let vars: Vec<_> = p.spec().variables.iter().map(|v| v.name.as_str()).collect();
    assert_eq!(vars.len(), STATE_DIM);
    assert_eq!(&vars[..3], ["eye_x", "eye_y", "marker_x"]);
    assert_eq!(&vars[16..], ["light", "music", "monkey_x", "monkey_y"]);
}

#[test]
fn the_seventeen_abstractions_resolve_against_the_state() {
    let p = env();
    let library = &p.spec().abstractions;
    assert_eq!(library.len(), 17);
    let targets = OptionTarget::all();
    for (i, abs) in library.iter().enumerate() {
        let m = AbstractionMap::new(abs, STATE_DIM, NUM_ACTIONS).unwrap();
        let (inputs, basis) = match i {
            0..15 => {
                assert_eq!(abs.name, targets[i].name());
                (2, 121)
            }
            15 => (2, 121),
            _ => (120, 1320),
        };
        assert_eq!(
            (m.inputs(), m.basis().unwrap().len()),
            (inputs, basis),
            "{}",
            abs.name
        );
        assert_eq!(m.actions().len(), 13);
    }
    // The pair abstraction of the hand and the ball reads its Δx and Δy.
    let hand_ball = AbstractionMap::new(&library[14], STATE_DIM, NUM_ACTIONS).unwrap();
    let state = fixed_room().to_state();
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let v = hand_ball.map(&state, &mut rng).unwrap();
    assert!((v[0] - 0.21).abs() < 1e-12 && (v[1] - 0.2).abs() < 1e-12);
    let random = AbstractionMap::new(&library[15], STATE_DIM, NUM_ACTIONS).unwrap();
    assert!(
        random
            .map(&state, &mut rng)
            .unwrap()
            .iter()
            .all(|x| (0.0..1.0).contains(x))
    );
}

#[test]
fn the_spec_survives_the_codec() {
    use skillbus_wire::codec::{decode, encode};
    use skillbus_wire::msg::{EnvSpec, Message};
    let spec = env().spec().clone();
    let bytes = encode(&spec).unwrap();
    assert!(bytes.len() < 64 * 1024, "{} bytes", bytes.len());
    let back: EnvSpec = decode(Some(&EnvSpec::schema_id()), &bytes).unwrap();
    assert_eq!(back, spec);
}

#[test]
fn null_abstraction_features_by_hand() {
    // Light on, music off: setting 2, so features 60..90 are live and the rest read −1.
    let state = room_with([0.5, 0.5], [0.8, 0.5], [0.1, 0.9], true, false).to_state();
    let null = env().spec().abstractions[16].clone();
    let m = AbstractionMap::new(&null, STATE_DIM, NUM_ACTIONS).unwrap();
    let f = m.map(&state, &mut ChaCha8Rng::seed_from_u64(0)).unwrap();
    let close = |a: f64, b: f64| (a - b).abs() < 1e-12;
    // Pair p owns live features 60 + 2p (Δx) and 61 + 2p (Δy); p = 5·effector + object.
    let expected = [
        (60, 0.5 - 0.8), // eye − red
        (61, 0.5 - 0.2),
        (64, 0.5 - 0.5), // eye − switch
        (65, 0.5 - 0.71),
        (70, 0.8 - 0.8), // marker − red
        (71, 0.5 - 0.2),
        (76, 0.8 - 0.8), // marker − bell
        (77, 0.5 - 0.81),
        (88, 0.1 - 0.29), // hand − ball
        (89, 0.9 - 0.3),
    ];
    for (i, v) in expected {
        assert!(close(f[i], v), "feature {i}: {} != {v}", f[i]);
    }
    for (i, &x) in f.iter().enumerate() {
        if !(60..90).contains(&i) {
            assert_eq!(x, -1.0, "feature {i}");
        }
    }
    assert_eq!(task_feature_values(&state).unwrap(), f);
    // Switching the music on moves the live block to 90..120.
    let mut on = state;
    on[MUSIC] = 1.0;
    let g = m.map(&on, &mut ChaCha8Rng::seed_from_u64(0)).unwrap();
    assert_eq!(&g[90..], &f[60..90]);
    assert!(g[..90].iter().all(|&x| x == -1.0));
}
