//! Measures Pinball steps per second on one core.
//!
//! ```text
//! cargo run --release -p skillbus-sim --example pinball_speed -- \
//!     [--config simple|hard|…|FILE] [--steps N] [--seed S] [--rules java|rlpy] \
//!     [--max-steps N] [--actions FILE]
//! ```
//!
//! Actions are seeded random (ChaCha8) unless `--actions FILE` gives them as a string of digits
//! 0–4 (whitespace ignored), used in order and cycled. Episodes end at the goal or the step cap
//! (default 1000) and restart. Prints `steps_per_second=…` on the last line.

use std::process::ExitCode;
use std::time::Instant;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use skillbus_sim::pinball::{Pinball, PinballConfig, PinballOptions, Rules};
use skillbus_wire::Env;
use skillbus_wire::msg::Action;

struct Args {
    config: String,
    steps: u64,
    seed: u64,
    rules: Rules,
    max_steps: u64,
    actions: Option<String>,
}

fn parse_args() -> Result<Args, String> {
    let mut a = Args {
        config: "simple".into(),
        steps: 1_000_000,
        seed: 1,
        rules: Rules::Java,
        max_steps: 1000,
        actions: None,
    };
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        let mut value = || it.next().ok_or_else(|| format!("{flag} needs a value"));
        let num = |v: String| v.parse::<u64>().map_err(|e| format!("{flag}: {e}"));
        match flag.as_str() {
            "--config" => a.config = value()?,
            "--steps" => a.steps = num(value()?)?,
            "--seed" => a.seed = num(value()?)?,
            "--max-steps" => a.max_steps = num(value()?)?,
            "--actions" => a.actions = Some(value()?),
            "--rules" => {
                a.rules = match value()?.as_str() {
                    "java" => Rules::Java,
                    "rlpy" => Rules::Rlpy,
                    other => return Err(format!("--rules: expected java or rlpy, found {other}")),
                }
            }
            other => return Err(format!("unknown argument {other}")),
        }
    }
    Ok(a)
}

fn run(a: Args) -> Result<(), String> {
    let config = PinballConfig::resolve(&a.config).map_err(|e| e.to_string())?;
    let actions: Vec<u32> = match &a.actions {
        Some(path) => {
            let text = std::fs::read_to_string(path).map_err(|e| format!("{path}: {e}"))?;
            let acts: Vec<u32> = text
                .chars()
                .filter(|c| !c.is_whitespace())
                .map(|c| c.to_digit(10).unwrap_or(9))
                .collect();
            if acts.is_empty() || acts.iter().any(|&x| x > 4) {
                return Err(format!("{path}: expected a non-empty string of digits 0-4"));
            }
            acts
        }
        None => {
            let mut rng = ChaCha8Rng::seed_from_u64(a.seed);
            (0..a.steps.min(1 << 24))
                .map(|_| rng.random_range(0..5))
                .collect()
        }
    };
    let mut env = Pinball::new(
        config,
        PinballOptions {
            rules: a.rules,
            seed: a.seed,
            max_steps: Some(a.max_steps),
        },
    );
    env.reset(Some(a.seed)).map_err(|e| e.to_string())?;
    let (mut episodes, mut goals, mut ret) = (1_u64, 0_u64, 0.0);
    let start = Instant::now();
    for i in 0..a.steps as usize {
        let tr = env
            .step(&Action::Discrete(actions[i % actions.len()]))
            .map_err(|e| e.to_string())?;
        ret += tr.reward;
        if tr.done() {
            goals += u64::from(tr.terminal);
            episodes += 1;
            env.reset(None).map_err(|e| e.to_string())?;
        }
    }
    let secs = start.elapsed().as_secs_f64();
    let rate = a.steps as f64 / secs;
    println!(
        "config={} rules={:?} steps={} episodes={episodes} goals={goals} return={ret} seconds={secs:.3}",
        a.config, a.rules, a.steps
    );
    println!("steps_per_second={rate:.0}");
    Ok(())
}

fn main() -> ExitCode {
    match parse_args().and_then(run) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("pinball_speed: {e}");
            ExitCode::FAILURE
        }
    }
}
