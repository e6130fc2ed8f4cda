//! `first-episode.csv`: how every condition's runs begin against the level a base condition
//! (flat) reaches by its last ten episodes, for the seed's claim that agents given pre-learned
//! options start far above it. Printed as well.

use std::path::{Path, PathBuf};

use super::Result;
use crate::{ExperimentResult, StartReport};

use super::write_text;
use crate::CsvText;
use crate::format::FIRST_EPISODE_COLUMNS;

/// Writes `DIR/first-episode.csv` and adds one line per condition to `lines`; `None`
/// (nothing written) without a `base` condition. `cap` is the step cap per episode.
pub fn write_starts(
    result: &ExperimentResult,
    base: &str,
    cap: u64,
    dir: &Path,
    lines: &mut Vec<String>,
) -> Result<Option<PathBuf>> {
    let Some(b) = result.condition(base) else {
        return Ok(None);
    };
    let episodes = result.episodes;
    let w = 10.min(episodes);
    let level = b.window_stats(episodes - w..episodes).mean;
    let mut out = CsvText::new(&FIRST_EPISODE_COLUMNS);
    for c in &result.conditions {
        let s = c.start_report(level, cap);
        lines.push(line(&c.name, base, episodes - w + 1, episodes, cap, &s));
        out.row([
            c.name.clone(),
            s.runs.to_string(),
            format!("{:.1}", s.mean),
            format!("{:.1}", s.median),
            format!("{:.1}", s.level),
            s.above.to_string(),
            s.capped.to_string(),
        ]);
    }
    let path = dir.join("first-episode.csv");
    write_text(&path, &out.finish()?)?;
    Ok(Some(path))
}

fn line(name: &str, base: &str, lo: usize, hi: usize, cap: u64, s: &StartReport) -> String {
    format!(
        "{name}, episode 1: mean {:.0}, median {:.0}; above {base}'s mean over episodes {lo}-{hi} \
         ({:.0}) in {} of {} runs; {} at the {cap}-step cap",
        s.mean, s.median, s.level, s.above, s.runs, s.capped
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{ConditionResult, EpisodeRecord, RunResult};

    fn condition(name: &str, firsts: &[(f64, u64)], last: f64) -> ConditionResult {
        ConditionResult {
            name: name.into(),
            runs: firsts
                .iter()
                .enumerate()
                .map(|(i, &(ret, steps))| RunResult {
                    run: i,
                    seed: i as u64,
                    episodes: vec![EpisodeRecord::new(ret, steps), EpisodeRecord::new(last, 50)],
                })
                .collect(),
        }
    }

    #[test]
    fn writes_every_condition_against_the_base_level() {
        let dir = tempfile::tempdir().unwrap();
        let result = ExperimentResult {
            base_seed: 1,
            episodes: 2,
            conditions: vec![
                condition("flat", &[(-5000.0, 3000), (-20000.0, 100)], 6000.0),
                condition(
                    "given",
                    &[(8000.0, 200), (7000.0, 300), (-30000.0, 100)],
                    7000.0,
                ),
            ],
        };
        let path = write_starts(&result, "flat", 250, dir.path(), &mut Vec::new())
            .unwrap()
            .unwrap();
        let text = std::fs::read_to_string(path).unwrap();
        // flat's level: the mean over episodes 1-2 of its runs, (−5000 + 6000 − 20000 + 6000) / 4.
        assert_eq!(
            text,
            "condition,runs,mean,median,level,above_level,capped\n\
             flat,2,-12500.0,-12500.0,-3250.0,0,1\n\
             given,3,-5000.0,7000.0,-3250.0,2,1\n"
        );
        assert!(
            write_starts(&result, "none", 100, dir.path(), &mut Vec::new())
                .unwrap()
                .is_none()
        );
    }

    #[test]
    fn the_printed_line() {
        let s = StartReport {
            runs: 300,
            mean: -3106.2,
            median: 5359.0,
            level: 6698.4,
            above: 118,
            capped: 50,
        };
        assert_eq!(
            line("given", "flat", 241, 250, 10_000, &s),
            "given, episode 1: mean -3106, median 5359; above flat's mean over episodes 241-250 \
             (6698) in 118 of 300 runs; 50 at the 10000-step cap"
        );
    }
}
