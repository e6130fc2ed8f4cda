//! The skill-chaining agent on a real Pinball table: the life of an option (creation on the
//! first goal, gestation, admission, initiation learning, convergence into a target event),
//! the tree rules (b_max, parents, exclusions), determinism, and options given to a new agent.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use skillbus_chaining::{ChainingAgent, ChainingConfig, InitialValue, OffPolicy, Stage, Target};
use skillbus_learn::FlatLearner;
use skillbus_sim::pinball::{Pinball, PinballConfig, PinballOptions};
use skillbus_wire::Env;

fn table(name: &str, seed: u64) -> Pinball {
    Pinball::new(
        PinballConfig::builtin(name).unwrap(),
        PinballOptions {
            seed,
            ..PinballOptions::default()
        },
    )
}

fn config() -> ChainingConfig {
    let mut c = ChainingConfig::pinball();
    c.tree.gestation = 3;
    c.task.max_steps = 3000;
    c
}

/// Runs `episodes` episodes; returns the per-episode (return, steps, reached the goal).
fn run(agent: &mut ChainingAgent, env: &mut Pinball, episodes: usize) -> Vec<(f64, u64, bool)> {
    (0..episodes)
        .map(|_| {
            let r = agent.episode(env, None, false).unwrap();
            // The goal gives +10 000; no episode without it gets near that.
            (
                r.record.ret,
                r.record.steps,
                r.record.ret > 0.0 && r.record.steps < 3000,
            )
        })
        .collect()
}

#[test]
fn an_option_is_created_at_the_first_goal_gestates_and_is_admitted() {
    let mut env = table("simple", 3);
    let cfg = config();
    let mut agent = ChainingAgent::new(env.spec(), cfg, 3).unwrap();
    let mut created_at = None;
    for e in 0..40u64 {
        let r = agent.episode(&mut env, None, false).unwrap();
        if created_at.is_none() && !agent.tree().nodes.is_empty() {
            created_at = Some(e);
            assert_eq!(r.changes.created, vec![0]);
            let root = &agent.tree().nodes[0];
            assert_eq!((root.event, root.parent, root.created), (0, None, e));
            assert!(root.gestating());
        }
        if let Some(c) = created_at {
            let root = &agent.tree().nodes[0];
            // g whole episodes after the creation episode.
            let admitted = e >= c + u64::from(cfg.tree.gestation);
            assert_eq!(!root.gestating(), admitted, "episode {e}, created {c}");
            if e == c + u64::from(cfg.tree.gestation) {
                assert!(r.changes.admitted.contains(&0));
                let q0 = root.initial_value.unwrap();
                // Admitted with Q(s, o) = the value it was given, everywhere.
                let s = [0.5, 0.5, 0.0, 0.0];
                let slot = agent.options().action_of(0).unwrap().unwrap();
                assert_eq!(slot, 5, "the first option is the sixth task action");
                let q = agent.options().task().q().weights(slot)[0];
                assert!((q - q0).abs() < 1e-9, "{q} vs {q0} at {s:?}");
            }
        }
    }
    let c = created_at.expect("the table is solved within 40 episodes");
    let root = &agent.tree().nodes[0];
    assert!(root.executions > 0, "the admitted option was never tried");
    assert!(root.successes <= root.executions);
    assert!(c < 20);
}

#[test]
fn the_tree_keeps_its_rules() {
    let mut env = table("simple", 5);
    let mut cfg = config();
    cfg.tree.max_branching = Some(2);
    let mut agent = ChainingAgent::new(env.spec(), cfg, 5).unwrap();
    run(&mut agent, &mut env, 80);
    let tree = agent.tree();
    assert!(!tree.nodes.is_empty());
    for (e, event) in tree.events.iter().enumerate() {
        assert!(
            event.options.len() <= 2,
            "event {e} has {} options",
            event.options.len()
        );
        if let Target::Initiation(owner) = event.target {
            assert!(
                tree.nodes[owner].converged(),
                "event of an unconverged option"
            );
        }
    }
    for (i, n) in tree.nodes.iter().enumerate() {
        assert!(tree.events[n.event].options.contains(&i));
        let links = agent.options().links(i).unwrap();
        assert_eq!(links.target, n.parent);
        if let Some(p) = n.parent {
            assert!(p < i, "parents come first");
            assert!(
                matches!(tree.nodes[p].stage, Stage::Converged { episode } if episode <= n.created)
            );
            // Never overlapping the parent or its ancestors.
            assert!(links.excluded.contains(&p));
            for a in tree.ancestors(p) {
                assert!(links.excluded.contains(&a));
            }
        }
        // Older siblings are excluded too.
        for &sib in tree.events[n.event].options.iter().filter(|&&s| s < i) {
            assert!(links.excluded.contains(&sib));
        }
        if let Stage::Converged { .. } = n.stage {
            assert!(n.positives > 0);
            assert!(
                tree.events
                    .iter()
                    .any(|e| e.target == Target::Initiation(i))
            );
        }
    }
}

#[test]
fn until_its_first_option_is_admitted_the_agent_is_the_flat_learner_with_its_seed() {
    let cfg = config();
    for seed in [2, 3, 4, 6] {
        let (mut env_c, mut env_f) = (table("simple", seed), table("simple", seed));
        let mut agent = ChainingAgent::new(env_c.spec(), cfg, seed).unwrap();
        let mut flat = FlatLearner::new(env_f.spec(), cfg.task.flat(), seed).unwrap();
        let mut same = 0;
        loop {
            let c = agent.episode(&mut env_c, None, false).unwrap();
            let f = flat.episode(&mut env_f, None).unwrap();
            assert_eq!(
                (c.record.ret, c.record.steps),
                (f.ret, f.steps),
                "seed {seed}, episode {same}"
            );
            same += 1;
            if !c.changes.admitted.is_empty() {
                break;
            }
            assert!(same < 60, "seed {seed}: no option admitted in 60 episodes");
        }
        // The goal option is created in some episode and gestates g whole episodes after it.
        assert!(same > cfg.tree.gestation as usize, "seed {seed}: {same}");
        // From then on it is not: over the next 40 episodes options run and the returns part.
        let (mut ran, mut parted) = (false, false);
        for _ in 0..40 {
            let c = agent.episode(&mut env_c, None, false).unwrap();
            let f = flat.episode(&mut env_f, None).unwrap();
            ran |= !c.record.options_used.is_empty();
            parted |= (c.record.ret, c.record.steps) != (f.ret, f.steps);
        }
        assert!(
            ran && parted,
            "seed {seed}: options ran {ran}, returns parted {parted}"
        );
    }
}

#[test]
fn runs_are_reproducible_from_the_seed() {
    let go = |seed| {
        let mut env = table("simple", seed);
        let mut agent = ChainingAgent::new(env.spec(), config(), seed).unwrap();
        run(&mut agent, &mut env, 25)
    };
    assert_eq!(go(7), go(7));
    assert_ne!(go(7), go(8));
}

#[test]
fn given_options_are_used_but_not_added_to() {
    let mut env = table("simple", 5);
    let mut agent = ChainingAgent::new(env.spec(), config(), 5).unwrap();
    run(&mut agent, &mut env, 60);
    let nodes = agent.tree().nodes.len();
    let admitted: Vec<usize> = (0..nodes)
        .filter(|&i| agent.options().action_of(i).unwrap().is_some())
        .collect();
    assert!(!admitted.is_empty(), "nothing learned to give");
    let learned = agent.into_options();
    let mut cfg = config();
    cfg.tree.discover = false;
    let mut env = table("simple", 2);
    let mut given = ChainingAgent::with_options(env.spec(), cfg, 2, learned).unwrap();
    assert_eq!(given.options().task().actions(), 5 + admitted.len());
    for &i in &admitted {
        let q0 = given.tree().nodes[i].initial_value.unwrap();
        let a = given.options().action_of(i).unwrap().unwrap();
        assert!((given.options().task().q().weights(a)[0] - q0).abs() < 1e-9);
    }
    let mut used = 0;
    let (mut executions, mut failures) = (0, 0);
    let outcomes = |a: &ChainingAgent| {
        a.tree().nodes.iter().fold((0, 0), |(x, f), n| {
            (x + n.executions, f + n.executions - n.successes)
        })
    };
    let before = outcomes(&given);
    for _ in 0..20 {
        let r = given.episode(&mut env, None, true).unwrap();
        assert!(r.changes.created.is_empty() && r.changes.admitted.is_empty());
        used += r.record.options_used.iter().map(|(_, n)| n).sum::<u32>();
        // Every step is counted once, and the option steps are the trace's.
        let s = r.split;
        assert_eq!(s.outside + s.inside + s.options, r.record.steps);
        let trace = r.trace.unwrap();
        let chosen = trace[..trace.len() - 1]
            .iter()
            .filter(|p| p.option.is_some())
            .count();
        assert_eq!(s.options, chosen as u64);
        assert!(s.failures <= s.executions);
        executions += s.executions;
        failures += s.failures;
    }
    let after = outcomes(&given);
    assert_eq!(
        (executions, failures),
        (after.0 - before.0, after.1 - before.1)
    );
    assert_eq!(given.tree().nodes.len(), nodes);
    assert!(used > 0, "the given options were never executed");
}

/// Runs seed `seed` until node 0 has converged and then been executed `after` more times (at
/// most `episodes` episodes); returns its classifier's example counts at convergence and at the
/// end, or `None` if that did not happen.
fn examples_after_convergence(
    seed: u64,
    keep_learning: bool,
    after: u32,
    episodes: usize,
) -> Option<(usize, usize)> {
    let mut env = table("simple", seed);
    let mut cfg = config();
    cfg.initiation.keep_learning = keep_learning;
    // With Q(s, a) as the initial value the goal option is mostly never executed (see
    // `the_goal_option_starts_at_the_goal_reward_with_backups`).
    cfg.option.initial_value = InitialValue::Backup;
    cfg.tree.max_branching = Some(1);
    let mut agent = ChainingAgent::new(env.spec(), cfg, seed).unwrap();
    let mut at = None;
    for _ in 0..episodes {
        agent.episode(&mut env, None, false).unwrap();
        let Some(root) = agent.tree().nodes.first() else {
            continue;
        };
        let examples = agent.options().option(0).unwrap().initiation().examples();
        match at {
            None if root.converged() => at = Some((root.executions, examples)),
            Some((x, e)) if root.executions >= x + after => return Some((e, examples)),
            _ => {}
        }
    }
    None
}

/// Seed `seed` with options learning everywhere until converged, and ending outside their sets
/// and starting only near their positives once converged: checks every episode that exactly
/// the unconverged nodes learn everywhere and exactly the converged ones have the other two,
/// up to `episodes` episodes or until a converged and an unconverged node have both been
/// seen; returns the agent if one converged.
fn until_converged(seed: u64, episodes: usize) -> Option<(ChainingAgent, Pinball)> {
    let mut env = table("simple", seed);
    let mut cfg = config();
    cfg.option.initial_value = InitialValue::Backup;
    cfg.option.off_policy = OffPolicy::UntilConverged;
    cfg.option.end_outside = true;
    cfg.option.start_distance = Some(0.05);
    cfg.tree.max_branching = Some(1);
    let mut agent = ChainingAgent::new(env.spec(), cfg, seed).unwrap();
    let mut seen = (false, false);
    for _ in 0..episodes {
        agent.episode(&mut env, None, false).unwrap();
        for (i, n) in agent.tree().nodes.iter().enumerate() {
            let everywhere = agent.options().off_policy_everywhere(i).unwrap();
            assert_eq!(everywhere, !n.converged(), "seed {seed}, node {i}");
            let outside = agent.options().end_outside(i).unwrap();
            assert_eq!(outside, n.converged(), "seed {seed}, node {i}");
            let start = agent.options().start_distance(i).unwrap();
            assert_eq!(
                start,
                n.converged().then_some(0.05),
                "seed {seed}, node {i}"
            );
            if n.converged() {
                seen.0 = true;
            } else {
                seen.1 = true;
            }
        }
        if seen == (true, true) {
            break;
        }
    }
    seen.0.then_some((agent, env))
}

#[test]
fn options_learn_everywhere_until_their_sets_converge_when_asked() {
    let (agent, env) = (1..8)
        .find_map(|seed| until_converged(seed, 120))
        .expect("no seed converged a set in 120 episodes");
    // Given to a fresh agent, the converged options learn in their sets only and end outside
    // them.
    let cfg = *agent.config();
    let learned = agent.into_options().converged_only();
    let n = learned.tree().nodes.len();
    let given = ChainingAgent::with_options(env.spec(), cfg, 2, learned).unwrap();
    assert!(n > 0);
    assert!((0..n).all(|i| !given.options().off_policy_everywhere(i).unwrap()));
    assert!((0..n).all(|i| given.options().end_outside(i).unwrap()));
    assert!((0..n).all(|i| given.options().start_distance(i).unwrap() == Some(0.05)));
}

#[test]
fn converged_initiation_sets_keep_learning_unless_frozen() {
    // The seed keeps updating a converged set (ch. 5: "updated thereafter as in Chapter 3");
    // before, a converged set was frozen, so states it failed from were never removed. Both
    // settings behave the same until the set converges, so one seed serves both.
    let (seed, (at, end)) = (1..8)
        .find_map(|seed| examples_after_convergence(seed, true, 3, 120).map(|r| (seed, r)))
        .expect("no seed converged its goal option in 120 episodes");
    assert!(end > at, "no example added after convergence: {at} → {end}");
    let (at, end) = examples_after_convergence(seed, false, 3, 120).unwrap();
    assert_eq!(at, end, "a frozen set was trained");
}

/// Episodes until node 0 is admitted (at most 60); the agent then.
fn admitted_root(initial_value: InitialValue, seed: u64) -> ChainingAgent {
    let mut env = table("simple", seed);
    let mut cfg = config();
    cfg.option.initial_value = initial_value;
    let mut agent = ChainingAgent::new(env.spec(), cfg, seed).unwrap();
    for _ in 0..60 {
        agent.episode(&mut env, None, false).unwrap();
        if agent.tree().nodes.first().is_some_and(|n| !n.gestating()) {
            return agent;
        }
    }
    panic!("node 0 not admitted in 60 episodes");
}

#[test]
fn the_goal_option_starts_at_the_goal_reward_with_backups() {
    // The goal is reached by the triggering transitions themselves, so their one-step backup is
    // the goal reward; the task's Q(s, a) there is still far below it after a few episodes
    // (the reason the default-admitted goal option is hardly ever chosen).
    let q0 = |v| admitted_root(v, 4).tree().nodes[0].initial_value.unwrap();
    assert_eq!(q0(InitialValue::Backup), 10_000.0);
    let q = q0(InitialValue::Q);
    assert!(q < 5_000.0, "Q(s, a) of the triggering transitions: {q}");
}

#[test]
fn a_trigger_window_seeds_the_set_with_the_states_before_each_trigger() {
    // The same seeds behave identically until the first goal, so both agents create the goal
    // option in the same episode, from the same trajectory.
    let window = 40;
    let gestating = |w: u32| {
        let mut env = table("simple", 3);
        let mut cfg = config();
        cfg.initiation.trigger_window = w;
        let mut agent = ChainingAgent::new(env.spec(), cfg, 3).unwrap();
        for _ in 0..40 {
            agent.episode(&mut env, None, false).unwrap();
            if !agent.tree().nodes.is_empty() {
                break;
            }
        }
        let root = agent
            .tree()
            .nodes
            .first()
            .expect("a goal option within 40 episodes");
        assert!(root.gestating());
        root.triggers.clone()
    };
    let one = gestating(1);
    let many = gestating(window);
    assert_eq!(one.len(), 1, "the creating trigger alone");
    assert_eq!(
        many.len(),
        window as usize,
        "the last {window} states of the episode"
    );
    // The window ends with the triggering state itself, and its states are distinct steps.
    assert_eq!(many.last(), one.last());
    assert!(many.windows(2).all(|p| p[0] != p[1]));
}

/// Over `episodes` episodes of seed `seed` at b_max = 1: how many sets converged, and how many
/// of them had never failed an execution by then.
fn convergences(after_failure: bool, seed: u64, episodes: usize) -> (usize, usize) {
    let mut env = table("simple", seed);
    let mut cfg = config();
    cfg.tree.max_branching = Some(1);
    cfg.initiation.converge_after_failure = after_failure;
    // The goal option is then chosen where it is available (see
    // `the_goal_option_starts_at_the_goal_reward_with_backups`).
    cfg.option.initial_value = InitialValue::Backup;
    let mut agent = ChainingAgent::new(env.spec(), cfg, seed).unwrap();
    let (mut converged, mut unfailed) = (0, 0);
    for _ in 0..episodes {
        let r = agent.episode(&mut env, None, false).unwrap();
        for &n in &r.changes.converged {
            let node = &agent.tree().nodes[n];
            converged += 1;
            unfailed += usize::from(node.executions == node.successes);
        }
    }
    (converged, unfailed)
}

#[test]
fn a_set_converges_only_after_a_failure_when_asked() {
    // By default a set that has only ever succeeded converges as soon as its weights settle
    // (typically two episodes after admission, on a handful of positives); with the flag its
    // convergence waits for a failed execution.
    let (seeds, episodes) = (1..3u64, 60);
    let without: Vec<_> = seeds
        .clone()
        .map(|s| convergences(false, s, episodes))
        .collect();
    assert!(
        without.iter().any(|&(_, unfailed)| unfailed > 0),
        "no set converged on successes alone: {without:?}"
    );
    let with: Vec<_> = seeds.map(|s| convergences(true, s, episodes)).collect();
    assert!(with.iter().all(|&(_, unfailed)| unfailed == 0), "{with:?}");
    assert!(
        with.iter().any(|&(c, _)| c > 0),
        "nothing converged: {with:?}"
    );
}

#[test]
fn a_failure_or_success_step_outside_zero_to_one_is_refused() {
    let env = table("simple", 1);
    for bad in [1.5, -0.1, f64::NAN] {
        for success in [false, true] {
            let mut cfg = config();
            let name = if success {
                cfg.option.success_step = bad;
                "success_step"
            } else {
                cfg.option.failure_step = bad;
                "failure_step"
            };
            let Err(err) = ChainingAgent::new(env.spec(), cfg, 1) else {
                panic!("{name} = {bad} was accepted");
            };
            assert!(err.to_string().contains(name), "{err}");
        }
    }
    for bad in [-0.1, f64::NAN, f64::INFINITY] {
        let mut cfg = config();
        cfg.option.start_distance = Some(bad);
        let Err(err) = ChainingAgent::new(env.spec(), cfg, 1) else {
            panic!("start_distance = {bad} was accepted");
        };
        assert!(err.to_string().contains("start_distance"), "{err}");
    }
    let mut cfg = config();
    cfg.option.failure_step = 1.0;
    cfg.option.success_step = 1.0;
    assert!(ChainingAgent::new(env.spec(), cfg, 1).is_ok());
}
