//! Diagnostic of how far an option's policy reaches: runs chaining run RUN of `skillbus
//! experiment pinball-chaining` (table `simple`, Java rules, the run setup of `common`,
//! b_max from the command line) for EPISODES episodes, then takes the states of one more
//! episode and, for the goal option o0, starts its ε-greedy policy from the states k steps
//! before the ball first entered its initiation set (TRIALS times each) and counts how often it
//! reaches the goal within s_max steps.
//!
//! `cargo run --release -p skillbus-chaining --example option_reach -- [RUN] [EPISODES]
//! [MAX_BRANCHING] [TRIALS] [COMPLETION_REWARD] [EVERYWHERE]` (defaults 0, 250, 1, 20, 0, 0;
//! EVERYWHERE 1: `--option-off-policy everywhere`).

mod common;

use common::{arg, chaining_run};
use skillbus_chaining::{ChainingAgent, OffPolicy};
use skillbus_wire::Env;
use skillbus_wire::msg::Action;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let episodes = arg(2, 250);
    let trials = arg(4, 20);
    let (mut cfg, seed, mut env) = chaining_run(arg(1, 0), arg(3, 1))?;
    cfg.option.completion_reward = arg(5, 0) as f64;
    if arg(6, 0) == 1 {
        cfg.option.off_policy = OffPolicy::Everywhere;
    }
    let mut agent = ChainingAgent::new(env.spec(), cfg, seed)?;
    for _ in 0..episodes {
        agent.episode(&mut env, None, false)?;
    }
    let trace = agent
        .episode(&mut env, None, true)?
        .trace
        .unwrap_or_default();
    let states: Vec<Vec<f64>> = trace.into_iter().map(|p| p.state).collect();
    let mut entry = None;
    for (t, s) in states.iter().enumerate() {
        if agent.available_at(s)?.contains(&0) {
            entry = Some(t);
            break;
        }
    }
    let Some(entry) = entry else {
        println!(
            "the last episode never entered o0's set ({} states)",
            states.len()
        );
        return Ok(());
    };
    println!(
        "last episode: {} states, enters o0's set at step {entry}",
        states.len()
    );
    let mut policy = agent.options().option(0)?.policy().clone();
    for k in [0usize, 1, 2, 5, 10, 20, 40, 80, 160] {
        let Some(t) = entry.checked_sub(k) else {
            break;
        };
        let start: [f64; 4] = states[t][..].try_into()?;
        let (mut reached, mut steps) = (0, 0u64);
        for _ in 0..trials {
            env.reset_to(start);
            let mut s = start.to_vec();
            for n in 1..=cfg.tree.max_skill_steps {
                let tr = env.step(&Action::Discrete(policy.act(&s)?))?;
                if tr.terminal {
                    reached += 1;
                    steps += u64::from(n);
                    break;
                }
                s = tr.next_state;
            }
        }
        println!(
            "{k:>3} steps before entry {:?}: reached the goal {reached}/{trials} (mean {:.0} steps)",
            states[t]
                .iter()
                .map(|v| (v * 100.0).round() / 100.0)
                .collect::<Vec<_>>(),
            steps as f64 / f64::from(reached.max(1))
        );
    }
    Ok(())
}
