//! The skill tree each chaining run ends with, one row per run in `trees.csv`: how many options
//! it made, admitted and converged, how deep it grew, and whether the admitted options'
//! initiation sets contain the table's start states — the given options can only start a
//! task well from where they cover it (seed §3.4).

use std::path::{Path, PathBuf};

use super::{Result, write_text};
use crate::CsvText;
use crate::format::CHAINING_TREES_COLUMNS;
use skillbus_chaining::{ChainingAgent, ChainingError};
use skillbus_sim::pinball::PinballConfig;

/// One run's final tree.
#[derive(Debug, Clone, PartialEq)]
pub struct TreeRow {
    pub run: usize,
    /// Options created.
    pub options: usize,
    /// Options added to the task's actions (gestation over).
    pub admitted: usize,
    /// Options whose initiation sets have converged (target events of the tree).
    pub converged: usize,
    /// Options on the longest path from the goal (1: the goal's options only; 0: no options).
    pub depth: usize,
    /// Start states (ball at rest at a start point of the table) in some admitted option's set.
    pub starts_covered: usize,
    pub starts: usize,
}

impl TreeRow {
    /// The tree `agent` ends run `run` with, on `table`.
    pub fn of(
        agent: &mut ChainingAgent,
        table: &PinballConfig,
        run: usize,
    ) -> std::result::Result<TreeRow, ChainingError> {
        let mut starts_covered = 0;
        for &[x, y] in table.starts() {
            if !agent.available_at(&[x, y, 0.0, 0.0])?.is_empty() {
                starts_covered += 1;
            }
        }
        let tree = agent.tree();
        let nodes = &tree.nodes;
        Ok(TreeRow {
            run,
            options: nodes.len(),
            admitted: nodes.iter().filter(|n| n.initial_value.is_some()).count(),
            converged: nodes.iter().filter(|n| n.converged()).count(),
            depth: (0..nodes.len())
                .map(|n| tree.depth(n) + 1)
                .max()
                .unwrap_or(0),
            starts_covered,
            starts: table.starts().len(),
        })
    }
}

/// Writes `trees.csv` (rows sorted by run) and adds a summary line to `lines`.
pub fn write_trees(rows: &mut [TreeRow], dir: &Path, lines: &mut Vec<String>) -> Result<PathBuf> {
    rows.sort_by_key(|r| r.run);
    let path = dir.join("trees.csv");
    let mut t = CsvText::new(&CHAINING_TREES_COLUMNS);
    for r in rows.iter() {
        t.row(
            [
                r.run,
                r.options,
                r.admitted,
                r.converged,
                r.depth,
                r.starts_covered,
                r.starts,
            ]
            .map(|n| n.to_string()),
        );
    }
    write_text(&path, &t.finish()?)?;
    if !rows.is_empty() {
        let n = rows.len() as f64;
        let mean = |f: fn(&TreeRow) -> usize| rows.iter().map(f).sum::<usize>() as f64 / n;
        let covering = rows.iter().filter(|r| r.starts_covered > 0).count();
        lines.push(format!(
            "final trees: {:.1} options per run ({:.1} converged), depth {:.1}; the start state is in an admitted option's set in {covering} of {} runs",
            mean(|r| r.options),
            mean(|r| r.converged),
            mean(|r| r.depth),
            rows.len()
        ));
    }
    Ok(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_are_sorted_and_written() {
        let dir = std::env::temp_dir().join(format!("skillbus-trees-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let row = |run, starts_covered| TreeRow {
            run,
            options: 3,
            admitted: 2,
            converged: 1,
            depth: 2,
            starts_covered,
            starts: 1,
        };
        let mut rows = vec![row(1, 0), row(0, 1)];
        let path = write_trees(&mut rows, &dir, &mut Vec::new()).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert_eq!(
            text,
            "run,options,admitted,converged,depth,starts_covered,starts\n0,3,2,1,2,1,1\n1,3,2,1,2,0,1\n"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
