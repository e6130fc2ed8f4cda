//! What the diagnostic examples share: their positional arguments and the experiment's run
//! setup (table `simple`, Java rules, base seed 1 or `CHAINING_SEED`, Table 3.1 defaults or
//! the TOML file `CHAINING_CONFIG`, with a given b_max).

use skillbus_chaining::ChainingConfig;
use skillbus_learn::run::run_seed;
use skillbus_sim::pinball::{Pinball, PinballConfig, PinballOptions, Rules};

/// Positional argument `i`, or `default`.
pub fn arg(i: usize, default: u64) -> u64 {
    std::env::args()
        .nth(i)
        .and_then(|a| a.parse().ok())
        .unwrap_or(default)
}

/// Run `run` of `skillbus experiment pinball-chaining` with b_max = `b` (0: unbounded): its
/// configuration, seed and table. The environment variable `CHAINING_CONFIG` names a TOML file
/// (the experiment's `--chaining-config`) whose settings replace Table 3.1's first;
/// `CHAINING_SEED` is the experiment's base seed (`--seed`, default 1).
pub fn chaining_run(
    run: u64,
    b: u64,
) -> Result<(ChainingConfig, u64, Pinball), Box<dyn std::error::Error>> {
    let mut cfg = ChainingConfig::pinball();
    if let Ok(path) = std::env::var("CHAINING_CONFIG") {
        let text = std::fs::read_to_string(&path)?;
        cfg = ChainingConfig::from_toml(&text, &path, cfg)?;
    }
    cfg.tree.max_branching = (b > 0).then_some(u32::try_from(b)?);
    // The experiment's base seed (`--seed`), 1 unless `CHAINING_SEED` says otherwise.
    let base = match std::env::var("CHAINING_SEED") {
        Ok(s) => s.parse()?,
        Err(_) => 1,
    };
    let seed = run_seed(base, run);
    Ok((cfg, seed, table(seed)?))
}

/// The first Pinball instance under the Java rules, seeded.
pub fn table(seed: u64) -> Result<Pinball, Box<dyn std::error::Error>> {
    Ok(Pinball::new(
        PinballConfig::resolve("simple")?,
        PinballOptions {
            rules: Rules::Java,
            seed,
            max_steps: None,
        },
    ))
}
