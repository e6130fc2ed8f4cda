//! How a condition's runs begin: their first episode against a level, such as the mean that
//! another condition reaches by its last episodes (seed §3.4: agents given pre-learned options
//! start far above what flat agents eventually learn). The mean alone hides how: a few episodes
//! that run to the step cap pull it far below the typical run, so the median, the count above
//! the level and the count at the cap come with it.

use crate::run::ConditionResult;
use skillbus_stats::{median, summarize};

/// The first episodes of one condition's runs.
#[derive(Debug, Clone, PartialEq)]
pub struct StartReport {
    /// Runs with a first episode.
    pub runs: usize,
    pub mean: f64,
    pub median: f64,
    /// The level compared with.
    pub level: f64,
    /// Runs whose first return is above `level`.
    pub above: usize,
    /// Runs whose first episode took `cap` steps or more (cut at the step cap).
    pub capped: usize,
}

impl ConditionResult {
    /// The first episode of every run against `level`, counting those of `cap` steps or more.
    #[must_use]
    pub fn start_report(&self, level: f64, cap: u64) -> StartReport {
        let first: Vec<_> = self
            .runs
            .iter()
            .filter_map(|r| r.episodes.first())
            .collect();
        let returns: Vec<f64> = first.iter().map(|e| e.ret).collect();
        StartReport {
            runs: returns.len(),
            mean: summarize(&returns).mean,
            median: median(&returns),
            level,
            above: returns.iter().filter(|&&r| r > level).count(),
            capped: first.iter().filter(|e| e.steps >= cap).count(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::RunResult;
    use skillbus_learn::run::EpisodeRecord;

    fn run(run: usize, first: (f64, u64)) -> RunResult {
        RunResult {
            run,
            seed: run as u64,
            episodes: vec![
                EpisodeRecord::new(first.0, first.1),
                EpisodeRecord::new(9999.0, 1),
            ],
        }
    }

    #[test]
    fn first_episodes_by_hand() {
        // Two good starts, one middling, one cut at the cap far below.
        let c = ConditionResult {
            name: "given".into(),
            runs: vec![
                run(0, (8000.0, 300)),
                run(1, (7000.0, 500)),
                run(2, (2000.0, 2000)),
                run(3, (-40000.0, 10_000)),
            ],
        };
        let s = c.start_report(6000.0, 10_000);
        assert_eq!((s.runs, s.above, s.capped), (4, 2, 1));
        assert_eq!(s.mean, -5750.0);
        assert_eq!(s.median, 4500.0);
        assert_eq!(s.level, 6000.0);
        let none = ConditionResult {
            name: "empty".into(),
            runs: Vec::new(),
        };
        let e = none.start_report(0.0, 10);
        assert_eq!((e.runs, e.above, e.capped), (0, 0, 0));
        assert!(e.mean.is_nan() && e.median.is_nan());
    }
}
