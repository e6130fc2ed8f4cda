//! Diagnostic of the "given options" condition of `skillbus experiment pinball-chaining`: runs
//! one chaining run exactly as the experiment does (same table, rules, run seed, config), hands
//! its final options to a fresh agent as the given condition does, and prints what the options
//! are and what the given agent does with them in its first episodes.
//!
//! `cargo run --release -p skillbus-chaining --example given_options -- [RUN] [EPISODES]
//! [GIVEN_EPISODES] [MAX_BRANCHING]` (defaults 0, 250, 5, 1).

mod common;

use common::{arg, chaining_run, table};
use skillbus_bus::Env;
use skillbus_bus::msg::Action;
use skillbus_chaining::{ChainingAgent, SkillTree, Stage, TracePoint};
use skillbus_learn::harness::splitmix64_mix;

fn stage(s: &Stage) -> String {
    match s {
        Stage::Gestating { episodes_left, .. } => format!("gestating ({episodes_left} left)"),
        Stage::Learning { .. } => "learning".into(),
        Stage::Converged { episode } => format!("converged at {episode}"),
    }
}

fn print_tree(tree: &SkillTree) {
    for (i, n) in tree.nodes.iter().enumerate() {
        println!(
            "  o{i}: parent {:?}, created {}, {}, Q0 {:?}, executions {}, successes {}, positives {}",
            n.parent,
            n.created,
            stage(&n.stage),
            n.initial_value.map(|q| q.round()),
            n.executions,
            n.successes,
            n.positives
        );
    }
}

/// Consecutive steps chosen by the same option (or by primitives: `None`).
fn segments(path: &[TracePoint]) -> Vec<(Option<usize>, usize)> {
    let mut out: Vec<(Option<usize>, usize)> = Vec::new();
    for p in &path[..path.len().saturating_sub(1)] {
        match out.last_mut() {
            Some((o, n)) if *o == p.option => *n += 1,
            _ => out.push((p.option, 1)),
        }
    }
    out
}

fn show_segments(path: &[TracePoint]) -> String {
    segments(path)
        .iter()
        .map(|(o, n)| match o {
            Some(o) => format!("o{o}×{n}"),
            None => format!("p×{n}"),
        })
        .collect::<Vec<_>>()
        .join(" ")
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let run = arg(1, 0);
    let episodes = arg(2, 250);
    let given_episodes = arg(3, 5);
    let b = arg(4, 1);
    // The chaining run, as the experiment's `chain`.
    let (cfg, seed, mut env) = chaining_run(run, b)?;
    let mut agent = ChainingAgent::new(env.spec(), cfg, seed)?;
    let mut last = None;
    for e in 0..episodes {
        let r = agent.episode(&mut env, None, e + 1 == episodes)?;
        if e % 25 == 24 || e + 1 == episodes {
            println!(
                "chaining episode {e}: return {:.0}, steps {}, options {}",
                r.record.ret,
                r.record.steps,
                agent.tree().nodes.len()
            );
        }
        last = r.trace;
    }
    println!("tree after {episodes} episodes of chaining (run {run}, seed {seed:#x}):");
    print_tree(agent.tree());
    if let Some(p) = &last {
        println!("last chaining episode: {}", show_segments(p));
    }
    let s0 = env.reset(None)?.state;
    let q = agent.task_values(&s0)?;
    println!(
        "chaining agent's own Q(s0, .) = {:?}",
        q.iter().map(|v| v.round()).collect::<Vec<_>>()
    );

    // The given condition, with the converged options (the experiment's `--given-options
    // converged`, its default).
    let learned = agent.into_options().converged_only();
    let mut given = cfg;
    given.tree.discover = false;
    let gseed = splitmix64_mix(seed ^ 0x6769_7665_6e5f_6f70);
    let mut env = table(gseed)?;
    let mut agent = ChainingAgent::with_options(env.spec(), given, gseed, learned)?;
    for e in 0..given_episodes {
        let before: Vec<(u32, u32)> = agent
            .tree()
            .nodes
            .iter()
            .map(|n| (n.executions, n.successes))
            .collect();
        let obs = env.reset(None)?;
        let q = agent.task_values(&obs.state)?;
        let (mut a, mut o) = agent.begin(&obs.state)?;
        let init0: Vec<usize> = agent
            .options()
            .initiation_now()
            .iter()
            .enumerate()
            .filter(|&(_, &b)| b)
            .map(|(i, _)| i)
            .collect();
        let mut path = Vec::new();
        let mut state = obs.state;
        let (mut ret, mut steps, mut covered) = (0.0, 0u64, 0u64);
        loop {
            let tr = env.step(&Action::Discrete(a))?;
            path.push(TracePoint {
                state: std::mem::take(&mut state),
                option: o,
            });
            ret += tr.reward;
            steps += 1;
            let cut = !tr.terminal && (tr.truncated || steps >= given.task.max_steps);
            let next = agent.observe(tr.reward, &tr.next_state, tr.terminal)?;
            if agent.options().initiation_now().iter().any(|&b| b) {
                covered += 1;
            }
            state = tr.next_state;
            match next {
                Some((na, no)) if !cut => (a, o) = (na, no),
                _ => break,
            }
        }
        path.push(TracePoint {
            state,
            option: None,
        });
        agent.end_episode()?;
        println!(
            "given episode {e}: return {ret:.0}, steps {steps}, states in some initiation set {covered}"
        );
        println!(
            "  Q(s0, .) = {:?}; initiation sets containing s0: {init0:?}",
            q.iter().map(|v| v.round()).collect::<Vec<_>>()
        );
        for (i, n) in agent.tree().nodes.iter().enumerate() {
            let (x, s) = before[i];
            if n.executions > x {
                let len: Vec<usize> = segments(&path)
                    .iter()
                    .filter(|(oo, _)| *oo == Some(i))
                    .map(|&(_, k)| k)
                    .collect();
                println!(
                    "  o{i}: {} executions, {} succeeded, segment lengths {len:?}",
                    n.executions - x,
                    n.successes - s
                );
            }
        }
        println!("  path: {}", show_segments(&path));
    }
    Ok(())
}
