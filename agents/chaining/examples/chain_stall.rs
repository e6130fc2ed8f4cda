//! Diagnostic of where a skill chain stops growing: runs chaining run RUN of `skillbus experiment
//! pinball-chaining` (table `simple`, Java rules, the run setup of `common`, b_max from the
//! command line) and prints, every EVERY episodes and whenever the tree changes, for each admitted
//! option how many task decisions were taken inside its initiation set, how often it was chosen
//! there, and the mean of Q(s, o) − max_a Q(s, a) over those decisions; and how close the ball
//! came to the states it left for the goal while the goal option gestated (4-D distance, and the
//! velocity distance where the position is within 0.05), and the steps taken under each option — the goal option's set before its
//! first success — and, for each set that converged, how many examples, executions and successes
//! it had then. Ends with the tree.
//!
//! `cargo run --release -p skillbus-chaining --example chain_stall -- [RUN] [EPISODES]
//! [MAX_BRANCHING] [EVERY]` (defaults 0, 250, 1, 25).

mod common;

use common::{arg, chaining_run};
use skillbus_chaining::{ChainingAgent, Stage};
use skillbus_wire::Env;
use skillbus_wire::msg::Action;

fn dist(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y) * (x - y))
        .sum::<f64>()
        .sqrt()
}

/// Per admitted option: decisions inside its set, times chosen, Σ (Q(s, o) − best primitive).
#[derive(Default, Clone)]
struct Use {
    inside: u64,
    chosen: u64,
    gap: f64,
    /// Steps taken under the option.
    steps: u64,
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let run = arg(1, 0);
    let episodes = arg(2, 250);
    let b = arg(3, 1);
    let every = arg(4, 25).max(1);
    let (cfg, seed, mut env) = chaining_run(run, b)?;
    let mut agent = ChainingAgent::new(env.spec(), cfg, seed)?;
    let primitives = agent.options().primitives();
    // States the ball left for the goal while the goal option gestated.
    let mut before_goal: Vec<Vec<f64>> = Vec::new();
    for e in 0..episodes {
        let goal_gestating = agent.tree().nodes.first().is_none_or(|n| n.gestating());
        let (mut near, mut near_v) = (f64::INFINITY, f64::INFINITY);
        let mut uses = vec![Use::default(); agent.tree().nodes.len()];
        let obs = env.reset(None)?;
        let (mut a, mut o) = agent.begin(&obs.state)?;
        let mut state = obs.state;
        let mut running: Option<usize> = None;
        let (mut ret, mut steps) = (0.0, 0u64);
        loop {
            // A task decision: no option was running, or a new one starts (an option chosen
            // again right after it ended is not seen).
            if running.is_none() || o != running {
                let q = agent.task_values(&state)?;
                let best = q[..primitives].iter().copied().fold(f64::MIN, f64::max);
                let now = agent.options().initiation_now().to_vec();
                for (i, u) in uses.iter_mut().enumerate() {
                    if let (Some(true), Some(k)) = (now.get(i), agent.options().action_of(i)?) {
                        u.inside += 1;
                        u.gap += q[k] - best;
                        u.chosen += u64::from(o == Some(i));
                    }
                }
            }
            running = o;
            if let Some(u) = o.and_then(|i| uses.get_mut(i)) {
                u.steps += 1;
            }
            let tr = env.step(&Action::Discrete(a))?;
            ret += tr.reward;
            steps += 1;
            if goal_gestating && tr.terminal {
                before_goal.push(state.clone());
            }
            if !goal_gestating {
                for g in &before_goal {
                    near = near.min(dist(g, &state));
                    if dist(&g[..2], &state[..2]) < 0.05 {
                        near_v = near_v.min(dist(&g[2..], &state[2..]));
                    }
                }
            }
            let cut = !tr.terminal && (tr.truncated || steps >= cfg.task.max_steps);
            let next = agent.observe(tr.reward, &tr.next_state, tr.terminal)?;
            state = tr.next_state;
            match next {
                Some((na, no)) if !cut => (a, o) = (na, no),
                _ => break,
            }
        }
        let (changes, _) = agent.end_episode()?;
        if e % every == every - 1 || !changes.is_empty() {
            let mut line = format!(
                "episode {e}: return {ret:.0}, steps {steps}, nearest pre-goal state {near:.3} \
                 (velocity {near_v:.3}), {changes:?}"
            );
            for &n in &changes.converged {
                let node = &agent.tree().nodes[n];
                line.push_str(&format!(
                    " | o{n} converged on {} examples ({} executions, {} successes)",
                    agent.options().option(n)?.initiation().examples(),
                    node.executions,
                    node.successes
                ));
            }
            for (i, u) in uses.iter().enumerate().filter(|(_, u)| u.inside > 0) {
                line.push_str(&format!(
                    " | o{i} inside {} chosen {} gap {:.0} steps {}",
                    u.inside,
                    u.chosen,
                    u.gap / u.inside as f64,
                    u.steps
                ));
            }
            println!("{line}");
        }
    }
    for (i, n) in agent.tree().nodes.iter().enumerate() {
        let stage = match n.stage {
            Stage::Gestating { .. } => "gestating".to_owned(),
            Stage::Learning { test, .. } => format!("learning ({test:?})"),
            Stage::Converged { episode } => format!("converged at {episode}"),
        };
        println!(
            "o{i}: parent {:?}, created {}, {stage}, Q0 {:.0}, executions {}, successes {}, \
             positives {}",
            n.parent,
            n.created,
            n.initial_value.unwrap_or(f64::NAN),
            n.executions,
            n.successes,
            n.positives
        );
    }
    Ok(())
}
