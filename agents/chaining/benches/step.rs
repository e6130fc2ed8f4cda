//! One step of the skill-chaining agent on Pinball (environment step included): an agent that
//! creates no options (the task's Sarsa step plus the agent's bookkeeping; compare the flat
//! learner in `skillbus-learn`'s `sarsa` bench) and an agent after 60 episodes of chaining
//! (its options learning off-policy, every initiation set evaluated once per state; it goes on
//! learning, and creating options, while measured).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use criterion::{Criterion, criterion_group, criterion_main};
use skillbus_chaining::{ChainingAgent, ChainingConfig};
use skillbus_sim::pinball::{Pinball, PinballConfig, PinballOptions};
use skillbus_wire::Env;
use skillbus_wire::msg::Action;

fn setup(episodes: usize, discover: bool) -> (ChainingAgent, Pinball) {
    let mut env = Pinball::new(
        PinballConfig::builtin("simple").unwrap(),
        PinballOptions {
            seed: 8,
            ..PinballOptions::default()
        },
    );
    let mut cfg = ChainingConfig::pinball();
    cfg.task.max_steps = 3000;
    cfg.tree.discover = discover;
    let mut agent = ChainingAgent::new(env.spec(), cfg, 8).unwrap();
    for _ in 0..episodes {
        agent.episode(&mut env, None, false).unwrap();
    }
    (agent, env)
}

fn bench(c: &mut Criterion) {
    for (name, episodes, discover) in [
        ("chaining_step/no_options", 0, false),
        ("chaining_step/after_60_episodes", 60, true),
    ] {
        let (mut agent, mut env) = setup(episodes, discover);
        let options = agent.tree().nodes.len();
        let mut next: Option<u32> = None;
        c.bench_function(&format!("{name} ({options} options)"), |b| {
            b.iter(|| {
                let a = match next {
                    Some(a) => a,
                    None => agent.begin(&env.reset(None).unwrap().state).unwrap().0,
                };
                let tr = env.step(&Action::Discrete(a)).unwrap();
                next = agent
                    .observe(tr.reward, &tr.next_state, tr.terminal)
                    .unwrap()
                    .filter(|_| !tr.truncated)
                    .map(|(a, _)| a);
                if next.is_none() {
                    agent.end_episode().unwrap();
                }
            });
        });
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
