//! `skillbus compare A.csv B.csv`: Welch tests, window by window, that condition A's runs
//! return more than condition B's, from two per-episode CSVs of any experiments (each run's
//! mean return over a window is one sample), and paired t and signed-rank tests when both ran
//! on the same seeds. The experiments' own `tests.csv` are written by the same code.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use skillbus_experiments::CsvText;
use skillbus_experiments::studies::write_text;
use skillbus_experiments::tests_csv::{TESTS_COLUMNS, test_line, test_row};
use skillbus_experiments::windows::{compare_files, parse_window};

#[derive(Debug, Args)]
pub struct CompareArgs {
    /// Per-episode CSV of the condition expected to do better (e.g. `out/chaining.csv`).
    pub a: PathBuf,
    /// Per-episode CSV of the condition it is tested against (e.g. `baseline/flat.csv`).
    pub b: PathBuf,
    /// Episode windows, 1-based and inclusive: `41-50`, or `1` for one episode; comma-separated
    /// (default: episode 1, episodes 41–50 and the last ten of the shorter file).
    #[arg(long, value_delimiter = ',')]
    pub windows: Vec<String>,
    /// Also write the table as CSV (the columns of an experiment's `tests.csv`).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

pub fn run(a: CompareArgs) -> Result<()> {
    let windows: Vec<_> = a
        .windows
        .iter()
        .map(|w| parse_window(w))
        .collect::<Result<_, _>>()?;
    let c = compare_files(&a.a, &a.b, &windows)?;
    let mut csv = CsvText::new(&TESTS_COLUMNS);
    for t in &c.tests {
        println!("{}", test_line(&c.a.name, &c.b.name, t));
        csv.row(test_row(&c.a.name, &c.b.name, t));
    }
    if let Some(path) = &a.out {
        write_text(path, &csv.finish()?)?;
        println!("wrote {}", path.display());
    }
    Ok(())
}
