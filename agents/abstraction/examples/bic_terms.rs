//! The terms of the BIC (seed Fig. 4.2 lines 15–21) per abstraction on Playroom sample
//! trajectories: m, the sample size n, the weighted error e, ln β, ll, the penalty ½|Φ| ln n
//! and the BIC of the correct pair, a correlated wrong pair, the random and the null
//! abstraction after k = 1..K trajectories, for several ρ and sample counts; then how often
//! each kind of abstraction wins over many runs.
//!
//! `cargo run --release -p skillbus-abstraction --example bic_terms -- [random|optimal] [RUNS] [K]`

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use skillbus_abstraction::{Fit, SampleCount, Selector, SelectorConfig};
use skillbus_sim::playroom::{
    NUM_ACTIONS, OptionTarget, STATE_DIM, SamplePolicy, abstraction_library, option_trajectory,
};

const RHOS: [f64; 3] = [0.9, 0.95, 1.0];
const MAX_STEPS: usize = 10_000;

fn selector(rho: f64, count: SampleCount, seed: u64) -> Selector {
    let config = SelectorConfig {
        rho,
        selection_order: Some(2),
        seed,
        sample_count: count,
        ..SelectorConfig::default()
    };
    match Selector::new(&abstraction_library(), STATE_DIM, NUM_ACTIONS, config) {
        Ok(s) => s,
        Err(e) => panic!("selector: {e}"),
    }
}

fn line(name: &str, f: &Fit) -> String {
    let penalty = 0.5 * f.parameters as f64 * f.effective_samples.ln();
    format!(
        "  {name:<12} m {:>6} n {:>9.2} q {:>4} e {:>11.4e} ln_beta {:>8.3} ll {:>11.2} pen {:>8.2} bic {:>11.2}",
        f.samples,
        f.effective_samples,
        f.parameters,
        f.error,
        f.ln_beta,
        f.log_likelihood,
        penalty,
        f.bic
    )
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let policy = match args.get(1).map(String::as_str) {
        Some("optimal") => SamplePolicy::Optimal,
        _ => SamplePolicy::Random,
    };
    let runs: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(15);
    let k_max: usize = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(6);
    let targets = OptionTarget::all();
    let library = abstraction_library();
    let name_of = |i: usize| library[i].name.clone();
    // The detailed terms for one run: hand-ball (a correlated wrong pair: hand-bell).
    let target = targets
        .iter()
        .copied()
        .find(|t| t.name() == "hand-ball")
        .unwrap_or(targets[0]);
    let shown = [
        target.name(),
        "hand-bell".to_owned(),
        "random".to_owned(),
        "null".to_owned(),
    ];
    println!("policy {}, target {}", policy.name(), target.name());
    for rho in RHOS {
        for count in SampleCount::ALL {
            if rho == 1.0 && count != SampleCount::Samples {
                continue; // every count is m at ρ = 1
            }
            println!("rho {rho}, n = {count}");
            let mut sel = selector(rho, count, 11);
            let mut rng = ChaCha8Rng::seed_from_u64(11);
            for k in 1..=k_max {
                let t = option_trajectory(&mut rng, target, policy, MAX_STEPS);
                if let Err(e) = sel.observe_trajectory(&t) {
                    panic!("observe: {e}");
                }
                let ranking = match sel.rank() {
                    Ok(r) => r,
                    Err(e) => panic!("rank: {e}"),
                };
                println!(
                    " k {k} (trajectory of {} steps): chosen {} ({:.3})",
                    t.rewards.len(),
                    name_of(ranking.best()),
                    ranking.confidence()
                );
                for name in &shown {
                    if let Some(Ok(f)) = ranking.get(name).map(|e| &e.fit) {
                        println!("{}", line(name, f));
                    }
                }
            }
        }
    }
    // Over `runs` runs (target r mod 15): how often the correct pair, another pair, the random
    // or the null abstraction is chosen at each k.
    println!("\nwins over {runs} runs: correct / other pair / random / null, k = 1..{k_max}");
    for rho in RHOS {
        for count in SampleCount::ALL {
            if rho == 1.0 && count != SampleCount::Samples {
                continue;
            }
            let mut wins = vec![[0usize; 4]; k_max];
            for run in 0..runs {
                let target = targets[run % targets.len()];
                let seed = 1000 + run as u64;
                let mut sel = selector(rho, count, seed);
                let mut rng = ChaCha8Rng::seed_from_u64(seed);
                for w in wins.iter_mut() {
                    let t = option_trajectory(&mut rng, target, policy, MAX_STEPS);
                    if let Err(e) = sel.observe_trajectory(&t) {
                        panic!("observe: {e}");
                    }
                    let best = match sel.rank() {
                        Ok(r) => name_of(r.best()),
                        Err(e) => panic!("rank: {e}"),
                    };
                    let kind = if best == target.name() {
                        0
                    } else if best == "random" {
                        2
                    } else if best == "null" {
                        3
                    } else {
                        1
                    };
                    w[kind] += 1;
                }
            }
            let cells: Vec<String> = wins
                .iter()
                .map(|w| format!("{}/{}/{}/{}", w[0], w[1], w[2], w[3]))
                .collect();
            println!("rho {rho:<5} n = {count:<10} {}", cells.join("  "));
        }
    }
}
