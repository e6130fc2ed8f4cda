//! The option agent on a continuous corridor: gestation (off-policy learning only), admission
//! with a caller-given initial value, option executions reported with their outcome, failed
//! executions not learned from, SMDP updates of the task value, intra-option value updates.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use skillbus_learn::options::{
    Choice, EndReason, EpisodeEnd, OptionAgent, OptionAgentConfig, OptionPolicy,
    OptionPolicyConfig, SkillOption,
};
use skillbus_learn::{
    AbstractionMap, Agent, FourierBasis, LogisticClassifier, LogisticConfig, TdConfig,
};
use skillbus_wire::msg::{Abstraction, FourierKind, FourierSpec, StateFeature};

/// x ∈ [0, 1]; action 0: x −= 0.1, action 1: x += 0.1 (clamped); x ≥ 0.95 is the goal.
fn env_step(x: f64, a: u32) -> (f64, f64, bool) {
    let next = (x + if a == 1 { 0.1 } else { -0.1 }).clamp(0.0, 1.0);
    (-1.0, next, next >= 0.95)
}

fn spec(order: u32) -> FourierSpec {
    FourierSpec {
        order,
        kind: FourierKind::Full,
    }
}

fn task_agent(seed: u64) -> Agent<FourierBasis> {
    let basis = FourierBasis::new(spec(3), vec![(0.0, 1.0)]).unwrap();
    Agent::new(basis, 2, TdConfig::sarsa(0.05, 1.0, 0.9, 0.1), seed).unwrap()
}

fn goal_option(max_steps: u32, seed: u64) -> SkillOption {
    let abs = Abstraction {
        name: "x".into(),
        features: vec![StateFeature::Var(0)],
        bounds: vec![(0.0, 1.0)],
        actions: None,
        fourier: spec(3),
    };
    let map = AbstractionMap::new(&abs, 1, 2).unwrap();
    let cfg = OptionPolicyConfig {
        alpha: 0.1,
        gamma: 1.0,
        epsilon: 0.0,
    };
    let policy = OptionPolicy::new(map, cfg, seed).unwrap();
    let init = LogisticClassifier::new(vec![(0.0, 1.0)], LogisticConfig::default()).unwrap();
    SkillOption::new(
        "to-goal",
        policy,
        Box::new(init),
        Box::new(EpisodeEnd),
        10.0,
        max_steps,
    )
    .unwrap()
}

/// Teaches `slot`'s initiation set that x < 0.5 is outside it.
fn right_half_only(agent: &mut OptionAgent, slot: usize) {
    let init = agent.option_mut(slot).unwrap().initiation_mut();
    let examples: Vec<(Vec<f64>, bool)> = (0..20)
        .map(|i| {
            let x = f64::from(i) / 19.0;
            (vec![x], x >= 0.5)
        })
        .collect();
    init.add_examples(&examples).unwrap();
    assert!(!init.predict(&[0.1]).unwrap());
    assert!(init.predict(&[0.9]).unwrap());
}

/// Runs one episode from `x0`; returns (steps, option executions ended).
fn episode(agent: &mut OptionAgent, x0: f64) -> (usize, Vec<skillbus_learn::options::OptionEnd>) {
    let mut x = x0;
    let mut d = agent.begin(&[x]).unwrap();
    let mut ends = Vec::new();
    for t in 1..=400 {
        let (r, next, done) = env_step(x, d.action);
        let o = agent.observe(r, &[next], done).unwrap();
        ends.extend(o.ended);
        match o.next {
            None => return (t, ends),
            Some(n) => {
                d = n;
                x = next;
            }
        }
    }
    (400, ends)
}

#[test]
fn gestation_admission_and_successful_executions() {
    let mut agent = OptionAgent::new(task_agent(1), OptionAgentConfig::default());
    let slot = agent.add_option(goal_option(50, 2));
    // Gestation: the option learns off-policy but is never chosen.
    for e in 0..30 {
        let (_, ends) = episode(&mut agent, 0.1 * f64::from(e % 9));
        assert!(ends.is_empty());
    }
    assert_eq!(agent.task().actions(), 2);
    let mut p = agent.option_mut(slot).unwrap().policy_mut().clone();
    for i in 0..9 {
        let x = 0.1 * f64::from(i);
        assert_eq!(p.greedy(&[x]).unwrap(), 1, "learned to go right at {x}");
    }

    // Admission with the caller's initial value: Q(s, o) equals it everywhere.
    let a = agent.admit(slot, 5.0).unwrap();
    assert_eq!(a, 2);
    assert_eq!(agent.action_of(slot).unwrap(), Some(2));
    for x in [0.0, 0.33, 0.9] {
        assert!((agent.task_values(&[x]).unwrap()[2] - 5.0).abs() < 1e-12);
    }
    assert!(agent.admit(slot, 1.0).is_err());

    // The optimistic value makes the agent try the option; it reaches the goal.
    let mut successes = 0;
    for _ in 0..20 {
        let (steps, ends) = episode(&mut agent, 0.0);
        for end in &ends {
            assert_eq!(end.slot, slot);
            if end.succeeded() {
                successes += 1;
                assert_eq!(end.reason, EndReason::Triggered);
                assert!(end.states.len() <= steps);
            }
        }
    }
    assert!(successes > 0);
    // SMDP updates moved Q(s, o) from its initial value toward the option's return.
    let q = agent.task_values(&[0.0]).unwrap();
    assert!((q[2] - 5.0).abs() > 1e-3, "{q:?}");
}

#[test]
fn failed_executions_are_reported_and_not_learned_from() {
    let mut agent = OptionAgent::new(task_agent(3), OptionAgentConfig::default());
    let slot = agent.add_option(goal_option(2, 4));
    agent.admit(slot, 1e6).unwrap();
    let before = agent.option(slot).unwrap().policy().q().clone();
    let d = agent.begin(&[0.0]).unwrap();
    assert_eq!(d.choice, Choice::Option(slot));
    let (r, x1, done) = env_step(0.0, d.action);
    let o = agent.observe(r, &[x1], done).unwrap();
    assert!(o.ended.is_none());
    assert_eq!(o.next.unwrap().choice, Choice::Option(slot));
    let (r, x2, done) = env_step(x1, o.next.unwrap().action);
    let o = agent.observe(r, &[x2], done).unwrap();
    let end = o.ended.expect("s_max = 2 reached");
    assert_eq!(end.reason, EndReason::TimedOut);
    assert_eq!(end.steps(), 2);
    assert_eq!(end.start_state(), &[0.0]);
    assert!((end.reward - -2.0).abs() < 1e-12);
    // The failed run's transitions were dropped.
    assert_eq!(agent.option(slot).unwrap().policy().q(), &before);
}

#[test]
fn an_execution_set_to_end_outside_its_set_fails_on_the_step_that_leaves_it() {
    // The set is x ≥ 0.5; the option's policy starts untrained. Per start, the first
    // execution's states with and without `end_outside`.
    let first_run = |end_outside: bool, x0: f64, seed: u64| {
        let mut agent = OptionAgent::new(task_agent(seed), OptionAgentConfig::default());
        let slot = agent.add_option(goal_option(30, seed));
        agent.admit(slot, 1e6).unwrap();
        right_half_only(&mut agent, slot);
        agent.set_end_outside(slot, end_outside).unwrap();
        assert_eq!(agent.end_outside(slot).unwrap(), end_outside);
        let (_, ends) = episode(&mut agent, x0);
        ends.into_iter().next().unwrap()
    };
    let mut left = 0;
    for seed in 0..8u32 {
        let x0 = 0.55 + 0.05 * f64::from(seed % 3);
        let seed = u64::from(seed);
        let end = first_run(true, x0, seed);
        let free = first_run(false, x0, seed);
        // Every state it acted in was inside the set.
        assert!(end.states.iter().all(|s| s[0] >= 0.5), "{:?}", end.states);
        match end.reason {
            EndReason::LeftSet => {
                left += 1;
                // The same execution without it goes on past the set.
                assert_ne!(free.reason, EndReason::LeftSet);
                assert!(free.states.len() > end.states.len());
                assert_eq!(free.states[..end.states.len()], end.states[..]);
            }
            EndReason::Triggered => assert_eq!(free, end),
            EndReason::TimedOut => panic!("timed out inside the set: {:?}", end.states),
        }
    }
    assert!(left > 0, "no execution left the set");
    let mut agent = OptionAgent::new(task_agent(1), OptionAgentConfig::default());
    assert!(agent.set_end_outside(3, true).is_err());
    assert!(agent.end_outside(0).is_err());
}

#[test]
fn a_start_distance_narrows_where_an_option_starts_not_its_set() {
    let mut agent = OptionAgent::new(task_agent(5), OptionAgentConfig::default());
    let slot = agent.add_option(goal_option(50, 6));
    agent.admit(slot, 1e6).unwrap();
    // Positives at x = 10/19, 11/19, …, 1; the set is x ≥ 0.5.
    right_half_only(&mut agent, slot);
    agent.set_start_distance(slot, Some(0.01)).unwrap();
    assert_eq!(agent.start_distance(slot).unwrap(), Some(0.01));
    // 0.55 is in the set but 0.024 from the nearest positive: the huge Q(s, o) cannot start it.
    assert!(matches!(
        agent.begin(&[0.55]).unwrap().choice,
        Choice::Primitive(_)
    ));
    assert_eq!(agent.initiation_now(), &[true]);
    assert!(!agent.option_available());
    // 0.9 is 0.005 from 17/19.
    assert_eq!(agent.begin(&[0.9]).unwrap().choice, Choice::Option(slot));
    agent.set_start_distance(slot, None).unwrap();
    assert_eq!(agent.begin(&[0.55]).unwrap().choice, Choice::Option(slot));
    for bad in [-0.1, f64::NAN, f64::INFINITY] {
        assert!(agent.set_start_distance(slot, Some(bad)).is_err());
    }
    assert!(agent.set_start_distance(1, Some(0.1)).is_err());
}

#[test]
fn a_failure_step_sets_the_task_value_at_the_failed_start_to_the_executions_return() {
    // From x = 0 an option limited to 2 steps fails; the task then continues from x2.
    let run = |failure_step: Option<f64>| {
        let cfg = OptionAgentConfig {
            failure_step,
            ..OptionAgentConfig::default()
        };
        let mut agent = OptionAgent::new(task_agent(3), cfg);
        let slot = agent.add_option(goal_option(2, 4));
        let o_index = agent.admit(slot, 10.0).unwrap();
        let d = agent.begin(&[0.0]).unwrap();
        assert_eq!(d.choice, Choice::Option(slot));
        let (r, x1, done) = env_step(0.0, d.action);
        let o = agent.observe(r, &[x1], done).unwrap();
        let (r, x2, done) = env_step(x1, o.next.unwrap().action);
        let q2 = agent.task_values(&[x2]).unwrap();
        let o = agent.observe(r, &[x2], done).unwrap();
        assert_eq!(o.ended.unwrap().reason, EndReason::TimedOut);
        let next = match o.next.unwrap().choice {
            Choice::Primitive(p) => p as usize,
            Choice::Option(_) => o_index,
        };
        let target = -2.0 + q2[next];
        (agent.task_values(&[0.0]).unwrap()[o_index], target)
    };
    // κ = 1: the SMDP update lands exactly on r + Q(s', a') at the start state.
    let (q, target) = run(Some(1.0));
    assert!((q - target).abs() < 1e-9, "{q} vs {target}");
    // κ = 0.5: halfway from the admission value 10.
    let (q, target) = run(Some(0.5));
    assert!(
        (q - (10.0 + 0.5 * (target - 10.0))).abs() < 1e-9,
        "{q} vs {target}"
    );
    // Without it the task's α moves it only part of the way.
    let (q, target) = run(None);
    assert!((q - target).abs() > 1.0 && q < 10.0, "{q} vs {target}");
}

#[test]
fn a_success_step_sets_the_task_value_at_the_start_to_the_executions_return() {
    let cfg = OptionAgentConfig {
        success_step: Some(1.0),
        ..OptionAgentConfig::default()
    };
    let mut agent = OptionAgent::new(task_agent(1), cfg);
    let slot = agent.add_option(goal_option(50, 2));
    // Gestation teaches the option to go right.
    for e in 0..30 {
        episode(&mut agent, 0.1 * f64::from(e % 9));
    }
    let o_index = agent.admit(slot, 5.0).unwrap();
    let d = agent.begin(&[0.0]).unwrap();
    assert_eq!(d.choice, Choice::Option(slot));
    let mut x = 0.0;
    let mut action = d.action;
    let end = loop {
        let (r, next, done) = env_step(x, action);
        let o = agent.observe(r, &[next], done).unwrap();
        if let Some(end) = o.ended {
            break end;
        }
        x = next;
        action = o.next.unwrap().action;
    };
    assert!(end.succeeded());
    // The goal ends the episode: the target is the execution's return alone.
    let q = agent.task_values(&[0.0]).unwrap()[o_index];
    assert!((q - end.reward).abs() < 1e-9, "{q} vs {}", end.reward);
}

#[test]
fn initiation_sets_mask_the_options() {
    let mut agent = OptionAgent::new(task_agent(5), OptionAgentConfig::default());
    let slot = agent.add_option(goal_option(50, 6));
    agent.admit(slot, 1e6).unwrap();
    right_half_only(&mut agent, slot);
    // Untrained (true everywhere) but never admitted: it masks nothing in.
    agent.add_option(goal_option(50, 7));
    // Despite its huge value the option is unavailable at 0.1, available at 0.9.
    assert!(matches!(
        agent.begin(&[0.1]).unwrap().choice,
        Choice::Primitive(_)
    ));
    assert!(!agent.option_available());
    assert_eq!(agent.begin(&[0.9]).unwrap().choice, Choice::Option(slot));
    assert!(agent.option_available());
}

#[test]
fn intra_option_value_updates_move_consistent_options() {
    // The option is admitted far below its worth and the task policy is greedy, so it is never
    // executed: only intra-option updates (from primitive "right" steps its policy agrees
    // with) can move Q(s, o).
    let mut moved = Vec::new();
    for intra in [false, true] {
        let cfg = OptionAgentConfig {
            intra_option_values: intra,
            ..OptionAgentConfig::default()
        };
        let mut agent = OptionAgent::new(task_agent(7), cfg);
        let slot = agent.add_option(goal_option(50, 8));
        for _ in 0..30 {
            episode(&mut agent, 0.0);
        }
        agent.admit(slot, -100.0).unwrap();
        agent.task_mut().control_mut().set_epsilon(0.0).unwrap();
        for _ in 0..5 {
            let (_, ends) = episode(&mut agent, 0.0);
            assert!(ends.is_empty(), "never executed");
        }
        moved.push(agent.task_values(&[0.5]).unwrap()[2]);
    }
    assert!((moved[0] + 100.0).abs() < 1e-9, "{moved:?}");
    assert!(moved[1] > -90.0, "{moved:?}");
}

#[test]
fn available_at_lists_admitted_options_whose_effective_sets_contain_a_state() {
    use skillbus_learn::options::OptionLinks;
    let mut agent = OptionAgent::new(task_agent(7), OptionAgentConfig::default());
    let half = |above: bool| -> Vec<(Vec<f64>, bool)> {
        (0..20)
            .map(|i| {
                let x = f64::from(i) / 19.0;
                (vec![x], (x >= 0.5) == above)
            })
            .collect()
    };
    // Slot 0: x ≥ 0.5. Slot 1 excludes slot 0 and is true everywhere (untrained). Slot 2 is
    // never admitted.
    let a = agent.add_option(goal_option(50, 1));
    agent
        .option_mut(a)
        .unwrap()
        .initiation_mut()
        .add_examples(&half(true))
        .unwrap();
    let links = OptionLinks {
        target: Some(a),
        excluded: vec![a],
    };
    let b = agent.add_linked_option(goal_option(50, 2), links).unwrap();
    agent.add_option(goal_option(50, 3));
    assert_eq!(agent.available_at(&[0.9]).unwrap(), Vec::<usize>::new());
    agent.admit(a, 1.0).unwrap();
    agent.admit(b, 1.0).unwrap();
    assert_eq!(agent.available_at(&[0.9]).unwrap(), vec![a]);
    assert_eq!(agent.available_at(&[0.1]).unwrap(), vec![b]);
    assert!(agent.available_at(&[f64::NAN]).is_err());
    // A query leaves the episode's sets alone (slot 2 is in its set, but not admitted).
    agent.begin(&[0.9]).unwrap();
    assert_eq!(agent.initiation_now(), &[true, false, true]);
    agent.available_at(&[0.1]).unwrap();
    assert_eq!(agent.initiation_now(), &[true, false, true]);
}

#[test]
fn off_policy_learning_outside_the_set_only_when_asked() {
    let mut changed = Vec::new();
    for everywhere in [false, true] {
        let cfg = OptionAgentConfig {
            off_policy_everywhere: everywhere,
            ..OptionAgentConfig::default()
        };
        let mut agent = OptionAgent::new(task_agent(9), cfg);
        let slot = agent.add_option(goal_option(50, 10));
        // Never chosen, and its set is x ≥ 0.5.
        agent.admit(slot, -1e6).unwrap();
        right_half_only(&mut agent, slot);
        let before = agent.option(slot).unwrap().policy().q().clone();
        // One primitive step from 0.1, outside the set.
        let d = agent.begin(&[0.1]).unwrap();
        assert!(matches!(d.choice, Choice::Primitive(_)));
        let (r, x1, done) = env_step(0.1, d.action);
        agent.observe(r, &[x1], done).unwrap();
        changed.push(agent.option(slot).unwrap().policy().q() != &before);
    }
    assert_eq!(changed, [false, true]);
}

#[test]
fn off_policy_learning_switched_per_slot() {
    // Everywhere by the configuration, then one slot confined to its set: it stops learning
    // from a step outside its set, the other slot goes on.
    let cfg = OptionAgentConfig {
        off_policy_everywhere: true,
        ..OptionAgentConfig::default()
    };
    let mut agent = OptionAgent::new(task_agent(9), cfg);
    let slots = [
        agent.add_option(goal_option(50, 10)),
        agent.add_option(goal_option(50, 11)),
    ];
    for &slot in &slots {
        agent.admit(slot, -1e6).unwrap();
        right_half_only(&mut agent, slot);
    }
    agent.set_off_policy_everywhere(slots[0], false).unwrap();
    assert!(agent.set_off_policy_everywhere(7, false).is_err());
    assert!(!agent.off_policy_everywhere(slots[0]).unwrap());
    assert!(agent.off_policy_everywhere(slots[1]).unwrap());
    let before: Vec<_> = slots
        .iter()
        .map(|&s| agent.option(s).unwrap().policy().q().clone())
        .collect();
    let d = agent.begin(&[0.1]).unwrap();
    assert!(matches!(d.choice, Choice::Primitive(_)));
    let (r, x1, done) = env_step(0.1, d.action);
    agent.observe(r, &[x1], done).unwrap();
    let changed: Vec<bool> = slots
        .iter()
        .zip(&before)
        .map(|(&s, b)| agent.option(s).unwrap().policy().q() != b)
        .collect();
    assert_eq!(changed, [false, true]);
}
