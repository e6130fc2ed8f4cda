//! Diagnostic of the "given options" condition of `skillbus experiment pinball-chaining`: runs
//! one chaining run exactly as the experiment does (same table, rules, run seed, config), hands
//! its final options to a fresh agent as the given condition does, and prints what the options
//! are and what the given agent does with them in its first episodes. Every 25 chaining
//! episodes it prints each option's successes and executions since the last such line, and
//! the chaining agent's steps split the same way as the given agent's; for
//! each given episode, where the steps went: primitive steps outside every admitted set,
//! primitive steps inside one, and steps under options, with their executions and failures.
//!
//! `cargo run --release -p skillbus-chaining --example given_options -- [RUN] [EPISODES]
//! [GIVEN_EPISODES] [MAX_BRANCHING]` (defaults 0, 250, 5, 1).

mod common;

use common::{arg, chaining_run, table};
use skillbus_chaining::{ChainingAgent, SkillTree, Stage, TracePoint};
use skillbus_wire::Env;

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
    let mut counted: Vec<(u32, u32)> = Vec::new();
    // Primitive steps outside every set, inside one, and option steps since the last line.
    let mut split = [0u64; 3];
    for e in 0..episodes {
        let r = agent.episode(&mut env, None, e + 1 == episodes)?;
        split[0] += r.split.outside;
        split[1] += r.split.inside;
        split[2] += r.split.options;
        if e % 25 == 24 || e + 1 == episodes {
            // Each option's successes / executions since the last line.
            let window: Vec<String> = agent
                .tree()
                .nodes
                .iter()
                .enumerate()
                .map(|(i, n)| {
                    let (x, s) = counted.get(i).copied().unwrap_or((0, 0));
                    format!("o{i} {}/{}", n.successes - s, n.executions - x)
                })
                .collect();
            counted = agent
                .tree()
                .nodes
                .iter()
                .map(|n| (n.executions, n.successes))
                .collect();
            println!(
                "chaining episode {e}: return {:.0}, steps {}, options {}; steps primitive \
                 outside/inside every set, under options: {split:?}; succeeded/executed: {}",
                r.record.ret,
                r.record.steps,
                agent.tree().nodes.len(),
                window.join(", ")
            );
            split = [0; 3];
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
    let gseed = skillbus_chaining::given::given_seed(seed);
    let mut env = table(gseed)?;
    let mut agent = ChainingAgent::with_options(env.spec(), given, gseed, learned)?;
    let [x, y] = *skillbus_sim::pinball::PinballConfig::resolve("simple")?
        .starts()
        .first()
        .ok_or("the table has no start point")?;
    let s0 = [x, y, 0.0, 0.0];
    for e in 0..given_episodes {
        let before: Vec<(u32, u32)> = agent
            .tree()
            .nodes
            .iter()
            .map(|n| (n.executions, n.successes))
            .collect();
        let q = agent.task_values(&s0)?;
        let init0 = agent.available_at(&s0)?;
        let r = agent.episode(&mut env, None, true)?;
        let path = r.trace.unwrap_or_default();
        let split = r.split;
        println!(
            "given episode {e}: return {:.0}, steps {}; primitive steps outside every set {}, \
             inside one {}; option steps {}, in {} executions of which {} failed",
            r.record.ret,
            r.record.steps,
            split.outside,
            split.inside,
            split.options,
            split.executions,
            split.failures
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
