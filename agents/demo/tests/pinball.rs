//! The Pinball demonstrator on the seed's two-start hard table: it reaches the goal from both
//! start points, its trajectories are what the simulator does with their actions, and they are
//! a function of the seed.
#![allow(clippy::unwrap_used)]

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use skillbus_demo::{DemoConfig, Demonstration, PinballDemonstrator, Planner, PlannerConfig};
use skillbus_sim::pinball::{Pinball, PinballConfig, PinballOptions, Rules};
use skillbus_wire::Env;
use skillbus_wire::msg::Action;

fn hard_two() -> PinballConfig {
    PinballConfig::builtin("hard-two").unwrap()
}

/// A cheaper planner than the default, for tests that only compare runs.
fn small() -> DemoConfig {
    DemoConfig {
        planner: PlannerConfig {
            blocks: 10,
            population: 24,
            elites: 4,
            iterations: 2,
            ..PlannerConfig::default()
        },
        max_steps: 600,
        ..DemoConfig::default()
    }
}

/// Replays the actions on a fresh environment from the first state; the states must match bit
/// for bit.
fn replays_exactly(d: &Demonstration) {
    let tr = &d.trajectory;
    tr.validate().unwrap();
    let s0 = &tr.states[0];
    let mut env = Pinball::new(hard_two(), PinballOptions::default());
    env.reset_to([s0[0], s0[1], s0[2], s0[3]]);
    for (t, a) in tr.actions.iter().enumerate() {
        let step = env.step(a).unwrap();
        assert_eq!(step.reward, tr.rewards[t]);
        let got: Vec<u64> = step.next_state.iter().map(|v| v.to_bits()).collect();
        let want: Vec<u64> = tr.states[t + 1].iter().map(|v| v.to_bits()).collect();
        assert_eq!(got, want, "step {t}");
        assert_eq!(step.terminal, tr.terminal && t + 1 == tr.actions.len());
    }
}

#[test]
fn reaches_the_goal_from_both_starts_of_hard_two() {
    let table = hard_two();
    let d = PinballDemonstrator::new(table.clone(), Rules::Java, DemoConfig::default()).unwrap();
    for (start, &[x, y]) in table.starts().iter().enumerate() {
        let demo = d.demonstrate(start, 0, 1).unwrap();
        let (steps, ret) = (demo.steps(), demo.total_return());
        println!("start {start}: {steps} steps, return {ret}");
        assert!(demo.reached_goal(), "start {start}: {steps} steps");
        assert_eq!(demo.trajectory.states[0], vec![x, y, 0.0, 0.0]);
        // Skill chaining after 250 episodes: about −20 000 on this table.
        assert!(steps <= 400, "start {start}: {steps} steps");
        assert!(ret >= 8_000.0, "start {start}: return {ret}");
        assert_eq!(demo.trajectory.id, format!("demo-s{start}-0"));
        assert_eq!(demo.trajectory.env, "pinball");
        replays_exactly(&demo);
    }
}

#[test]
fn demonstrations_are_a_function_of_seed_start_and_index() {
    let d = PinballDemonstrator::new(hard_two(), Rules::Java, small()).unwrap();
    let a = d.demonstrate(1, 0, 7).unwrap();
    assert_eq!(a, d.demonstrate(1, 0, 7).unwrap());
    // A second demonstrator (its own distance field) gives the same.
    let again = PinballDemonstrator::new(hard_two(), Rules::Java, small()).unwrap();
    assert_eq!(a, again.demonstrate(1, 0, 7).unwrap());
    let other_seed = d.demonstrate(1, 0, 8).unwrap();
    let other_index = d.demonstrate(1, 1, 7).unwrap();
    assert_ne!(a.trajectory.actions, other_seed.trajectory.actions);
    assert_ne!(a.trajectory.actions, other_index.trajectory.actions);
    replays_exactly(&other_index);
}

#[test]
fn planning_leaves_the_environment_where_it_was() {
    let mut env = Pinball::new(hard_two(), PinballOptions::default());
    env.reset(Some(1)).unwrap();
    for a in [0, 0, 1, 4] {
        env.step(&Action::Discrete(a)).unwrap();
    }
    let before = env.snapshot();
    let mut planner = Planner::for_env(small().planner, &env).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let acts = planner.next_actions(&mut env, |_| 0.0, &mut rng).unwrap();
    assert_eq!(acts.len(), small().planner.repeat);
    assert_eq!(env.snapshot(), before);
    assert_eq!(env.t(), 4);
}
