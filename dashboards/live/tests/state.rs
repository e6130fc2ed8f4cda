//! The dashboard's model under load and bad input: a flood of real Pinball transitions is
//! drawn at the rate asked with a bounded trail, a long learning curve is halved instead of
//! growing, skills and answers are capped, a skill that came before its env's spec gets its
//! initiation set when the spec comes, and undecodable messages are counted per key.
#![allow(clippy::unwrap_used)]

use skillbus_bus::msg::{Action, EpisodeStat};
use skillbus_dash::{DashState, Event, Limits};
use skillbus_sim::pinball::{Pinball, PinballConfig, PinballOptions};
use skillbus_wire::Env;

fn pinball() -> Pinball {
    Pinball::new(
        PinballConfig::resolve("simple").unwrap(),
        PinballOptions {
            max_steps: Some(5_000),
            ..PinballOptions::default()
        },
    )
}

#[test]
fn a_flood_of_transitions_is_decimated_and_the_trail_bounded() {
    let mut env = pinball();
    let limits = Limits::default();
    let mut s = DashState::new("t", limits);
    let events = s.spec("pinball", env.spec().clone());
    assert!(matches!(events.as_slice(), [Event::World { .. }]));
    env.reset(Some(1)).unwrap();
    let (mut drawn, mut steps) = (0, 0u64);
    // Steps 0.2 ms apart, drawn every 50 ms.
    loop {
        let t = env.step(&Action::Discrete((steps % 5) as u32)).unwrap();
        let ev = s.transition("pinball", &t, steps / 5);
        drawn += usize::from(matches!(ev, Some(Event::Agent { .. })));
        steps += 1;
        if t.done() {
            break;
        }
    }
    assert!(steps > 1_000, "{steps}");
    // One every 250 steps (50 ms at 0.2 ms a step), and the first and last.
    let expected = steps as usize / 250;
    assert!(
        (expected..=expected + 3).contains(&drawn),
        "{drawn} of {steps}"
    );
    let snap = s.snapshot();
    let world = &snap.worlds["pinball"];
    assert_eq!(world.trail.len(), limits.trail);
    assert_eq!(world.agent.as_ref().unwrap().t, steps);
    assert_eq!(snap.status.decimated, steps - drawn as u64);
}

#[test]
fn long_curves_are_halved_and_caps_hold() {
    let limits = Limits {
        points_per_agent: 100,
        skills: 3,
        services: 2,
        agents: 2,
        ..Limits::default()
    };
    let mut s = DashState::new("t", limits);
    let stat = |e: u64| EpisodeStat {
        interrupted: 0,
        agent: "a".into(),
        run: 0,
        episode: e,
        ret: -(e as f64),
        steps: 10,
        options_used: vec![],
    };
    for e in 0..1_000 {
        s.episode("a", &stat(e));
    }
    let n = s.snapshot().curves["a"].len();
    assert!((50..=100).contains(&n), "{n}");
    assert!(s.episode("b", &stat(0)).is_some());
    assert!(
        s.episode("c", &stat(0)).is_none(),
        "a third agent is over the cap"
    );
    for i in 0..5 {
        s.skill(skillbus_library::synth::skill(&format!("s{i}"), 1));
    }
    assert_eq!(s.snapshot().skills.len(), 3);
    // A newer version replaces; an older one or the same again changes nothing.
    assert!(s.skill(skillbus_library::synth::skill("s0", 3)).is_some());
    assert!(s.skill(skillbus_library::synth::skill("s0", 2)).is_none());
    assert!(s.skill(skillbus_library::synth::skill("s0", 3)).is_none());
    s.bad("sim/x/transitions");
    s.bad("sim/x/transitions");
    assert_eq!(s.status().bad["sim/x/transitions"], 2);
}

#[test]
fn a_skill_before_its_spec_is_drawn_when_the_spec_comes() {
    let mut s = DashState::new("t", Limits::default());
    let skill = skillbus_library::synth::skill_at("k", 1, &[0.2, 0.2, 0.5, 0.5], 0.2);
    let Some(Event::Skill { skill: view }) = s.skill(skill) else {
        panic!("no event")
    };
    assert!(view.heatmap.is_none());
    let events = s.spec("pinball", pinball().spec().clone());
    let drawn = events.iter().find_map(|e| match e {
        Event::Skill { skill } => skill.heatmap.clone(),
        _ => None,
    });
    let h = drawn.unwrap();
    let inside = h.cells.iter().filter(|&&c| c == 1).count();
    // A ball of radius 0.2 (scaled) about (0.2, 0.2): the lower left, not the upper right.
    assert!(inside > 0 && inside < h.n * h.n / 2, "{inside}");
    // The cell about (0.2, 0.2) is in, the upper right corner out.
    assert_eq!(h.cells[8 * h.n + 8], 1);
    assert_eq!(h.cells[h.n * h.n - 1], 0);
}

#[test]
fn a_selection_answer_is_ranked_by_posterior_and_old_answers_leave() {
    use skillbus_bus::msg::{
        AbstractionScore, FourierKind, FourierSpec, InitialWeights, SelectionReply,
    };
    let mut s = DashState::new(
        "t",
        Limits {
            services: 2,
            ..Limits::default()
        },
    );
    let score = |name: &str, posterior: f64| AbstractionScore {
        name: name.into(),
        features: 9,
        fit: Err("not fitted in this test".into()),
        log_posterior: posterior.ln(),
        posterior,
    };
    let reply = SelectionReply {
        service: "sel".into(),
        session: None,
        open: false,
        scores: vec![
            score("hand-ball", 0.1),
            score("eye-ball", 0.85),
            score("none", 0.05),
        ],
        chosen: 1,
        confidence: 0.85,
        initial: InitialWeights {
            abstraction: "eye-ball".into(),
            fourier: FourierSpec {
                order: 2,
                kind: FourierKind::Full,
            },
            inputs: 2,
            weights: vec![0.0; 9],
        },
        trajectories: 8,
        samples: 800,
    };
    let Event::Service { entry } = s.selection("sel", &reply, 1) else {
        panic!("not a service event")
    };
    assert_eq!(
        entry.summary,
        "chose eye-ball (posterior 0.850) after 8 trajectories"
    );
    let names: Vec<&str> = entry.detail["ranking"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["name"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["eye-ball", "hand-ball", "none"]);
    s.selection("sel", &reply, 2);
    s.selection("sel", &reply, 3);
    let times: Vec<u64> = s.snapshot().services.iter().map(|e| e.time_ms).collect();
    assert_eq!(times, [2, 3]);
}
