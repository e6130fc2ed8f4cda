//! `skillbus report DIR`: renders the learning curves of every harness result in a folder (and
//! its direct subfolders) to PNG and SVG beside each summary CSV.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Result, bail};
use clap::Args;
use skillbus_experiments::report;

#[derive(Debug, Args)]
pub struct ReportArgs {
    /// Folder holding harness results (summary CSVs); its direct subfolders are searched too.
    pub dir: PathBuf,
}

pub fn run(a: ReportArgs) -> Result<ExitCode> {
    let items = report::render_dir(&a.dir)?;
    if items.is_empty() {
        bail!(
            "no harness results in {} or its subfolders (looked for CSV files with the columns \
             condition,episode,n,mean,sd,ci95, as the experiment harness writes to summary.csv)",
            a.dir.display()
        );
    }
    let mut failed = 0_usize;
    for item in items {
        match item.result {
            Ok(paths) => {
                for p in paths {
                    println!("wrote {}", p.display());
                }
            }
            Err(e) => {
                failed += 1;
                eprintln!("error: {:#}", anyhow::Error::from(e));
            }
        }
    }
    Ok(if failed == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}
