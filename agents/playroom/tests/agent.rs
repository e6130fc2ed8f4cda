//! The Playroom agent on the real Continuous Playroom: option discovery, given and optimal
//! options reaching their targets, the selection commitment rule and its initial weights, and
//! determinism per seed.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::sync::{Arc, Mutex};

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use skillbus_abstraction::{LocalSession, Selection, SelectionSession, Selector, SessionError};
use skillbus_playroom::{
    OptionActions, OptionKind, PlayroomAgent, PlayroomConfig, SessionFactory, Skill, SkillLearner,
    SkillPolicy, SkillStart, local_sessions,
};
use skillbus_sim::playroom::features::abstraction_library;
use skillbus_sim::playroom::rules::apply;
use skillbus_sim::playroom::sample::start_room;
use skillbus_sim::playroom::{
    NUM_ACTIONS, OptionTarget, PlayAction, Playroom, PlayroomOptions, STATE_DIM, SamplePolicy,
};
use skillbus_wire::Env;
use skillbus_wire::msg::{Abstraction, Action, Trajectory};

fn env(seed: u64) -> Playroom {
    Playroom::new(PlayroomOptions {
        seed,
        max_steps: None,
    })
}

fn config(max_steps: u64) -> PlayroomConfig {
    PlayroomConfig {
        max_steps,
        ..PlayroomConfig::default()
    }
}

/// Runs one episode by hand, calling `check` after every observed step with the transition's
/// states.
fn drive(
    agent: &mut PlayroomAgent,
    env: &mut Playroom,
    mut check: impl FnMut(&PlayroomAgent, &[f64], &[f64]),
) {
    let cap = agent.config().max_steps;
    let obs = env.reset(None).unwrap();
    let mut state = obs.state;
    let mut a = agent.begin(&state).unwrap();
    let mut steps = 0;
    loop {
        let tr = env.step(&Action::Discrete(a)).unwrap();
        steps += 1;
        let last = !tr.terminal && steps >= cap;
        let next = agent
            .observe(tr.reward, &tr.next_state, tr.terminal, last)
            .unwrap();
        check(agent, &state, &tr.next_state);
        state = tr.next_state;
        match next {
            Some(n) => a = n,
            None => break,
        }
    }
    agent.end_episode();
}

#[test]
fn an_option_is_created_exactly_when_its_target_is_first_reached() {
    let mut e = env(11);
    let mut agent = PlayroomAgent::new(e.spec(), OptionKind::None, config(3000), 3, None).unwrap();
    assert!(agent.skills().is_empty());
    assert_eq!(agent.task().actions(), NUM_ACTIONS);
    let targets = OptionTarget::all();
    let mut achieved = vec![false; targets.len()];
    let mut creations = 0;
    for _ in 0..2 {
        drive(&mut agent, &mut e, |agent, s, s2| {
            for (i, t) in targets.iter().enumerate() {
                if !t.reached(s) && t.reached(s2) && !achieved[i] {
                    achieved[i] = true;
                    creations += 1;
                }
                assert_eq!(agent.skill(*t).is_some(), achieved[i], "{}", t.name());
            }
            assert_eq!(agent.task().actions(), NUM_ACTIONS + agent.skills().len());
        });
    }
    assert!(creations >= 3, "{creations}");
    assert_eq!(agent.skills().len(), creations);
    for s in agent.skills() {
        assert_eq!(s.abstraction(), "differences");
    }
}

#[test]
fn optimal_options_exist_from_the_start_and_reach_their_targets() {
    let mut e = env(5);
    let mut agent =
        PlayroomAgent::new(e.spec(), OptionKind::Optimal, config(3000), 9, None).unwrap();
    assert_eq!(agent.skills().len(), 15);
    assert_eq!(agent.task().actions(), NUM_ACTIONS + 15);
    for _ in 0..2 {
        agent.episode(&mut e, None).unwrap();
    }
    let (mut executions, mut successes) = (0, 0);
    for s in agent.skills() {
        assert_eq!(s.abstraction(), "optimal");
        executions += s.executions();
        successes += s.successes();
    }
    assert!(executions > 20, "{executions}");
    // Every execution reaches its target (at most 2 × 20 moves) but at most one per episode,
    // cut by the episode's end.
    assert!(executions - successes <= 2, "{successes}/{executions}");
}

#[test]
fn given_options_use_their_pair_and_reach_their_targets() {
    let mut e = env(6);
    let mut agent = PlayroomAgent::new(e.spec(), OptionKind::Given, config(4000), 4, None).unwrap();
    agent.episode(&mut e, None).unwrap();
    assert!(!agent.skills().is_empty());
    for s in agent.skills() {
        assert_eq!(s.abstraction(), s.name());
    }
    assert!(agent.skills().iter().map(|s| s.successes()).sum::<u64>() > 0);
}

/// A real in-process session that also keeps every selection it returned.
/// The selections a [`Recorder`] has returned, with the option they were for.
type Seen = Arc<Mutex<Vec<(String, Selection)>>>;

struct Recorder {
    inner: LocalSession,
    seen: Seen,
    target: String,
}

impl SelectionSession for Recorder {
    fn add(&mut self, trajectory: &Trajectory) -> Result<Selection, SessionError> {
        let s = self.inner.add(trajectory)?;
        self.seen
            .lock()
            .unwrap()
            .push((self.target.clone(), s.clone()));
        Ok(s)
    }
}

/// A selection option for `target` following the optimal policy, whose session records every
/// selection it returns.
fn recorded_selection_skill(
    target: OptionTarget,
    library: &[Abstraction],
    cfg: &PlayroomConfig,
) -> (Skill, Seen) {
    let seen: Seen = Arc::default();
    let selector = Selector::new(library, STATE_DIM, NUM_ACTIONS, cfg.selection.selector).unwrap();
    let session = Recorder {
        inner: LocalSession::new(selector),
        seen: seen.clone(),
        target: target.name(),
    };
    let skill = Skill::new(
        target,
        OptionKind::Selection,
        SkillPolicy::Optimal(target),
        Some(Box::new(session)),
        cfg,
        0,
    )
    .unwrap();
    (skill, seen)
}

/// Runs one execution of `skill` from a fresh layout (its policy's actions) to the end.
fn execute(skill: &mut Skill, rng: &mut ChaCha8Rng) {
    let mut room = start_room(rng, skill.target());
    let mut a = skill.begin(&room.to_state()).unwrap();
    for _ in 0..200 {
        apply(&mut room, PlayAction::from_index(a).unwrap());
        match skill.step(&room.to_state()).unwrap() {
            Some(n) => a = n,
            None => return,
        }
    }
    panic!("{} did not reach its target", skill.name());
}

#[test]
fn selection_commits_only_from_episode_five_at_95_percent_with_the_upgraded_fit() {
    // A selection option whose executions follow the optimal policy (the seed's optimal
    // sample trajectories): the rule, not the option's learning, is under test.
    let target = OptionTarget::all()[11]; // hand-green_button
    let cfg = PlayroomConfig::default();
    let library = abstraction_library();
    let (mut skill, seen) = recorded_selection_skill(target, &library, &cfg);
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    // Episodes 0–4: trajectories are collected, nothing is committed however confident.
    for episode in 0..5 {
        for _ in 0..3 {
            execute(&mut skill, &mut rng);
            let sw = skill.end_execution(episode, &library, &cfg, 1).unwrap();
            assert_eq!(sw, None);
        }
    }
    assert_eq!(skill.committed(), None);
    assert_eq!(skill.abstraction(), "optimal");
    assert_eq!(seen.lock().unwrap().len(), 15);
    // From episode 5 on the rule is consulted after every execution.
    let mut switched = None;
    for _ in 0..10 {
        execute(&mut skill, &mut rng);
        if let Some(sw) = skill.end_execution(5, &library, &cfg, 1).unwrap() {
            switched = Some(sw);
            break;
        }
    }
    let sw = switched.expect("no commitment after 25 optimal trajectories");
    let all = seen.lock().unwrap();
    let (_, sel) = all.last().unwrap();
    assert!(
        sel.confidence >= 0.95 && sel.ranking.trajectories >= 5,
        "{sw:?}"
    );
    assert_eq!(sw.to, sel.name());
    assert_eq!(
        sw.to,
        target.name(),
        "optimal samples select the correct pair"
    );
    assert_eq!((sw.from.as_str(), sw.episode), ("optimal", 5));
    assert_eq!(skill.abstraction(), sw.to);
    assert_eq!(skill.committed(), Some(11));
    let want = sel
        .initial
        .upgrade(library[11].fourier)
        .unwrap()
        .to_policy(NUM_ACTIONS);
    assert_eq!(skill.policy().agent().unwrap().to_policy(), want);
    // A cut execution is not a sample.
    let n = all.len();
    drop(all);
    let room = start_room(&mut rng, target);
    skill.begin(&room.to_state()).unwrap();
    skill.cut(&room.to_state()).unwrap();
    skill.end_execution(6, &library, &cfg, 1).unwrap();
    assert_eq!(seen.lock().unwrap().len(), n);
}

#[test]
fn selection_options_send_at_most_per_episode_trajectories_of_each_episode() {
    // Optimal executions from fresh layouts, 5 per episode over 5 episodes (before the rule
    // is consulted): with a cap of 3 the session gets the first 3 of each episode, without a
    // cap all 5.
    let target = OptionTarget::all()[11];
    let library = abstraction_library();
    for (cap, per) in [(Some(3), 3), (None, 5)] {
        let mut cfg = PlayroomConfig::default();
        cfg.selection.per_episode = cap;
        let (mut skill, seen) = recorded_selection_skill(target, &library, &cfg);
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        for episode in 0..5 {
            for _ in 0..5 {
                execute(&mut skill, &mut rng);
                assert_eq!(
                    skill.end_execution(episode, &library, &cfg, 1).unwrap(),
                    None
                );
            }
            let all = seen.lock().unwrap();
            assert_eq!(all.len() as u64, per * (episode + 1), "{cap:?}");
            assert_eq!(
                all.last().unwrap().1.ranking.trajectories,
                per * (episode + 1)
            );
        }
        assert_eq!(skill.successes(), 25);
    }
    let mut bad = PlayroomConfig::default();
    bad.selection.per_episode = Some(0);
    assert!(bad.validate().is_err());
}

/// One execution of `skill` whose moves follow the shortest path of `mover` (not the skill's
/// own choices), from a fresh layout, cut when `mover` reaches its target.
fn execute_toward(skill: &mut Skill, mover: OptionTarget, rng: &mut ChaCha8Rng) {
    let mut room = start_room(rng, mover);
    skill.begin(&room.to_state()).unwrap();
    while let Some(a) = mover.toward(&room) {
        apply(&mut room, a);
        let state = room.to_state();
        if mover.reached(&state) {
            skill.cut(&state).unwrap();
            return;
        }
        if skill.step(&state).unwrap().is_none() {
            return;
        }
    }
}

#[test]
fn a_switch_back_resumes_the_policy_learned_there() {
    // A two-pair library: trajectories along x's shortest paths commit to x, then y's paths
    // win y, then x's paths again win x back. Known answer: resuming, the option continues
    // with the very policy it left x with; restarting, with a new one from the fit.
    let all = OptionTarget::all();
    let x = all[0];
    let y = *all
        .iter()
        .find(|t| t.effector != x.effector && t.object != x.object)
        .unwrap();
    let library: Vec<_> = abstraction_library()
        .into_iter()
        .filter(|a| a.name == x.name() || a.name == y.name())
        .collect();
    assert_eq!(library.len(), 2);
    for resume in [true, false] {
        let mut cfg = PlayroomConfig::default();
        cfg.selection.reached_only = false;
        cfg.selection.per_episode = None;
        cfg.selection.resume = resume;
        let selector =
            Selector::new(&library, STATE_DIM, NUM_ACTIONS, cfg.selection.selector).unwrap();
        let mut skill = Skill::new(
            x,
            OptionKind::Selection,
            SkillPolicy::Optimal(x),
            Some(Box::new(LocalSession::new(selector))),
            &cfg,
            0,
        )
        .unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        // Runs executions along `mover`'s paths until the option switches; returns the
        // switch and the option's policy just before it.
        let mut until_switch = |skill: &mut Skill, mover: OptionTarget| {
            for _ in 0..400 {
                execute_toward(skill, mover, &mut rng);
                let before = skill.policy().agent().map(|a| a.to_policy());
                if let Some(sw) = skill.end_execution(5, &library, &cfg, 1).unwrap() {
                    return (sw, before);
                }
            }
            panic!("no switch along {}'s paths", mover.name());
        };
        let (commit, _) = until_switch(&mut skill, x);
        assert_eq!((commit.to.clone(), commit.resumed), (x.name(), false));
        let (away, left_x) = until_switch(&mut skill, y);
        assert_eq!((away.from.clone(), away.to.clone()), (x.name(), y.name()));
        assert!(!away.resumed);
        let (back, _) = until_switch(&mut skill, x);
        assert_eq!((back.from.clone(), back.to.clone()), (y.name(), x.name()));
        assert_eq!(back.resumed, resume);
        let now = skill.policy().agent().unwrap().to_policy();
        assert_eq!(now == left_x.unwrap(), resume, "resume = {resume}");
    }
}

#[test]
fn selection_agents_send_reached_executions_to_their_sessions() {
    let mut e = env(21);
    let cfg = config(4000);
    let library = e.spec().abstractions.clone();
    let seen: Seen = Arc::default();
    let factory: SessionFactory = {
        let (library, seen, sel_cfg) = (library.clone(), seen.clone(), cfg.selection.selector);
        Box::new(move |t: OptionTarget| {
            let selector = Selector::new(&library, STATE_DIM, NUM_ACTIONS, sel_cfg)?;
            Ok(Box::new(Recorder {
                inner: LocalSession::new(selector),
                seen: seen.clone(),
                target: t.name(),
            }) as Box<dyn SelectionSession>)
        })
    };
    let mut agent =
        PlayroomAgent::new(e.spec(), OptionKind::Selection, cfg, 8, Some(factory)).unwrap();
    let r = agent.episode(&mut e, None).unwrap();
    assert!(r.changes.switches.is_empty(), "episode 0 cannot commit");
    let all = seen.lock().unwrap();
    for s in agent.skills() {
        assert_eq!(s.abstraction(), "differences");
        let sent = all.iter().filter(|(n, _)| *n == s.name()).count() as u64;
        let cap = cfg.selection.per_episode.unwrap_or(u64::MAX);
        assert_eq!(sent, s.successes().min(cap), "{}", s.name());
    }
    assert!(!all.is_empty());
    assert!(PlayroomAgent::new(e.spec(), OptionKind::Selection, cfg, 8, None).is_err());
}

#[test]
fn the_same_seed_gives_the_same_episodes() {
    for kind in [OptionKind::Selection, OptionKind::Optimal] {
        let run = |seed: u64| {
            let mut e = env(seed);
            let cfg = config(1500);
            let sessions = (kind == OptionKind::Selection)
                .then(|| local_sessions(e.spec().abstractions.clone(), cfg.selection.selector));
            let mut agent = PlayroomAgent::new(e.spec(), kind, cfg, seed, sessions).unwrap();
            (0..2)
                .map(|_| agent.episode(&mut e, None).unwrap().record)
                .collect::<Vec<_>>()
        };
        let (a, b, c) = (run(2), run(2), run(3));
        assert_eq!(a, b, "{kind:?}");
        assert_ne!(a, c, "{kind:?}");
    }
}

#[test]
fn single_skill_selection_from_optimal_samples_picks_the_pair() {
    let target = OptionTarget::all()[7];
    let start = SkillStart::Selected {
        policy: SamplePolicy::Optimal,
        samples: 20,
        max_steps: 1000,
    };
    let mut l = SkillLearner::new(target, start, &PlayroomConfig::default(), 1000, 3).unwrap();
    let sel = l.selection().unwrap();
    assert_eq!(sel.ranking.trajectories, 20);
    assert_eq!(l.abstraction(), target.name());
    let abs = skillbus_sim::playroom::features::pair_abstraction(target);
    let want = sel
        .initial
        .upgrade(abs.fourier)
        .unwrap()
        .to_policy(NUM_ACTIONS);
    assert_eq!(l.policy().agent().unwrap().to_policy(), want);
    // Episodes end at the target or the cap and count their steps as −return.
    for _ in 0..3 {
        let r = l.episode().unwrap();
        assert!(r.steps >= 1 && r.steps <= 1000);
        assert_eq!(r.ret, -(r.steps as f64));
    }
}

#[test]
fn effector_options_move_only_their_effector_and_keep_the_fit_per_move() {
    let target = OptionTarget::all()[7]; // marker over the light switch
    let mut cfg = PlayroomConfig::default();
    cfg.option.actions = OptionActions::Effector;
    assert_eq!(cfg.option.actions.of(target), vec![4, 5, 6, 7]);
    assert_eq!(OptionActions::All.of(target), (0..13).collect::<Vec<u32>>());
    let start = SkillStart::Selected {
        policy: SamplePolicy::Optimal,
        samples: 20,
        max_steps: 1000,
    };
    let mut l = SkillLearner::new(target, start, &cfg, 400, 3).unwrap();
    // Q(s, a) = V(s) for each of the four moves.
    let abs = skillbus_sim::playroom::features::pair_abstraction(target);
    let want = l
        .selection()
        .unwrap()
        .initial
        .upgrade(abs.fourier)
        .unwrap()
        .to_policy(4);
    assert_eq!(l.policy().agent().unwrap().to_policy(), want);
    l.episode().unwrap();
    // In an agent, every primitive an effector option chooses is one of its moves.
    let mut e = env(8);
    let mut c = config(3000);
    c.option.actions = OptionActions::Effector;
    let mut agent = PlayroomAgent::new(e.spec(), OptionKind::Given, c, 4, None).unwrap();
    let mut checked = 0;
    drive(&mut agent, &mut e, |agent, _, _| {
        if let Some(s) = agent.running() {
            let e = s.target().effector.index() as u32;
            if let Some(a) = s.last_action() {
                assert!((4 * e..4 * e + 4).contains(&a), "{} chose {a}", s.name());
                checked += 1;
            }
        }
    });
    assert!(checked > 0);
}
