//! `skillbus merge --out DIR SHARD…`: an experiment's shards (`--shard I/N`) combined into the
//! files one whole run writes (`skillbus_experiments::merge`).

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Args;

#[derive(Debug, Args)]
pub struct MergeArgs {
    /// The shards' output folders (e.g. `out/shard-0-of-4 out/shard-1-of-4 …`), in any order.
    #[arg(required = true)]
    pub shards: Vec<PathBuf>,
    /// Where to write the merged results (its name titles the learning curves, as the output
    /// folder of a whole run does).
    #[arg(long)]
    pub out: PathBuf,
}

pub fn run(a: MergeArgs) -> Result<()> {
    let merged = skillbus_experiments::merge(&a.shards).context("merging the shards")?;
    let files = skillbus_experiments::write_results(&merged.result, &a.out)
        .with_context(|| format!("writing the merged results to {}", a.out.display()))?;
    for c in &merged.result.conditions {
        println!(
            "{}: {} runs × {} episodes",
            c.name,
            c.runs.len(),
            merged.result.episodes
        );
    }
    for p in &files {
        println!("wrote {}", p.display());
    }
    if !merged.left_out.is_empty() {
        println!(
            "not merged (a study's own files; those over all runs, such as tests.csv, can be \
             computed again from {}, e.g. with `skillbus compare`):",
            a.out.display()
        );
        for p in &merged.left_out {
            println!("  {}", p.display());
        }
    }
    Ok(())
}
