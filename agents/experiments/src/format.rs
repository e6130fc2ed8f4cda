//! The CSV formats: the harness's files (names, columns, the encoding of option usage) and
//! the columns of every study's own files (the `*_COLUMNS` constants, each documented).
//!
//! **Per-episode file** `DIR/<condition>.csv`, one row per run and episode, sorted by run then
//! episode:
//!
//! | column | type | meaning |
//! |---|---|---|
//! | `condition` | text | the condition's name |
//! | `run` | integer | run index, from 0 |
//! | `seed` | integer | the run's seed ([`run_seed`](super::run_seed)) |
//! | `episode` | integer | episode index within the run, from 0 |
//! | `return` | float | undiscounted return |
//! | `steps` | integer | primitive steps |
//! | `options` | text | option usage, `id:count` pairs joined by `;` (e.g. `o1:3;o2:5`), empty if none |
//!
//! **Summary file** `DIR/summary.csv`, one row per condition and episode, conditions in the
//! order given, then by episode:
//!
//! | column | type | meaning |
//! |---|---|---|
//! | `condition` | text | |
//! | `episode` | integer | from 0 |
//! | `n` | integer | runs that reached this episode |
//! | `mean` | float | mean return |
//! | `sd` | float | sample standard deviation (`NaN` if n < 2) |
//! | `ci95` | float | 95 % confidence half-width of the mean, Student t (`NaN` if n < 2) |
//!
//! Floats are written in Rust's shortest round-trip form (`NaN`, `inf`, `-inf` for non-finite
//! values), so a CSV read back gives the same bits. Readers find columns by header name and
//! ignore extra columns.

// The studies' own files, written through `CsvText` (fields quoted only when they must be;
// floats in Rust's shortest round-trip form unless a column says otherwise). `tests.csv`'s
// columns are in `tests_csv`, `steps-summary.csv` has the summary file's columns.

/// Columns of `accuracy.csv` (`experiment abstraction-accuracy` and `-confidence`), one row per
/// condition and number of sample trajectories k:
///
/// | column | type | meaning |
/// |---|---|---|
/// | `condition` | text | `POLICY-rhoRHO-oORDER`, then `-COUNT` unless the sample count is the default |
/// | `policy` | text | `optimal` or `random`, the sample trajectories' policy |
/// | `rho` | float | ρ |
/// | `order` | integer | the selection basis order |
/// | `trajectories` | integer | k |
/// | `runs` | integer | runs that reached k trajectories |
/// | `correct` | integer | of those, runs whose selection after k was correct |
/// | `fraction` | float | `correct / runs` |
/// | `lo95`, `hi95` | float | Wilson score 95 % interval of the fraction |
/// | `mean_correct_posterior` | float | mean posterior of the correct abstraction |
/// | `correct_posterior_ci95` | float | half-width of its 95 % t interval (`NaN` if runs < 2) |
/// | `mean_confidence` | float | mean posterior of the chosen abstraction |
/// | `mean_samples` | float | mean samples m in the first k trajectories |
/// | `cut` | integer | runs whose k-th trajectory was cut at the step cap |
/// | `sample_count` | text | the BIC's sample size n: `samples`, `weight-sum` or `kish` |
pub const ACCURACY_COLUMNS: [&str; 16] = [
    "condition",
    "policy",
    "rho",
    "order",
    "trajectories",
    "runs",
    "correct",
    "fraction",
    "lo95",
    "hi95",
    "mean_correct_posterior",
    "correct_posterior_ci95",
    "mean_confidence",
    "mean_samples",
    "cut",
    "sample_count",
];

/// Columns of `choices.csv` (the selection experiments), one row per condition, k and
/// abstraction chosen at least once: `condition`, `trajectories` (k), `abstraction` (its name),
/// `count` (runs that chose it after k trajectories).
pub const CHOICES_COLUMNS: [&str; 4] = ["condition", "trajectories", "abstraction", "count"];

/// Columns of `runs.csv` (the selection experiments), one row per run and sample trajectory:
///
/// | column | type | meaning |
/// |---|---|---|
/// | `condition` | text | as in `accuracy.csv` |
/// | `run`, `seed` | integer | the run and its seed |
/// | `target` | text | the option target, `EFFECTOR-OBJECT` |
/// | `trajectory` | integer | k, from 1 |
/// | `steps` | integer | the k-th trajectory's steps |
/// | `cut` | 0/1 | 1 if it was cut at the step cap |
/// | `chosen` | text | the abstraction chosen after it (`?` if none) |
/// | `correct` | 0/1 | 1 if that is the target's pair abstraction |
/// | `confidence` | float | the chosen one's posterior |
/// | `correct_posterior` | float | the correct one's posterior |
pub const SELECTION_RUNS_COLUMNS: [&str; 11] = [
    "condition",
    "run",
    "seed",
    "target",
    "trajectory",
    "steps",
    "cut",
    "chosen",
    "correct",
    "confidence",
    "correct_posterior",
];

/// Columns of `trees.csv` of `experiment pinball-chaining`, one row per chaining run, sorted by
/// run: `run`; the final tree's `options` (created), `admitted` (added to the task's actions),
/// `converged` (initiation sets converged) and `depth` (nodes on the longest chain); the
/// table's starts inside an admitted option's initiation set (`starts_covered`) of `starts`.
pub const CHAINING_TREES_COLUMNS: [&str; 7] = [
    "run",
    "options",
    "admitted",
    "converged",
    "depth",
    "starts_covered",
    "starts",
];

/// Columns of `given-first-steps.csv` (`experiment pinball-chaining`), one row per given run,
/// sorted by run: `run`; its first episode's `return` (1 decimal) and `steps`; of those steps,
/// primitive ones `outside` every given option's initiation set, primitive ones `inside` one,
/// and those under `options`; option `executions` and `failures` (executions that failed).
pub const GIVEN_FIRST_STEPS_COLUMNS: [&str; 8] = [
    "run",
    "return",
    "steps",
    "outside",
    "inside",
    "options",
    "executions",
    "failures",
];

/// Columns of `first-episode.csv` (the Pinball experiments with a flat condition), one row per
/// condition: `condition`, `runs`; the first episode's `mean` and `median` return; the `level`
/// (the flat condition's mean over its last ten episodes); runs whose first return is
/// `above_level`; runs whose first episode hit the step cap (`capped`). Floats 1 decimal.
pub const FIRST_EPISODE_COLUMNS: [&str; 7] = [
    "condition",
    "runs",
    "mean",
    "median",
    "level",
    "above_level",
    "capped",
];

/// Columns of `segments-K.csv` and `segments.csv` (`experiment pinball-cst`), one row per
/// segment of demonstration pair K (all pairs in `segments.csv`):
///
/// | column | type | meaning |
/// |---|---|---|
/// | `pair` | integer | K, from 1 |
/// | `trajectory` | integer | 0 or 1, the demonstration within the pair |
/// | `id` | text | its trajectory id |
/// | `segment` | integer | the segment's index in its chain, from 0 |
/// | `start`, `end` | integer | its steps `start..end` |
/// | `steps` | integer | `end - start` |
/// | `model` | integer | the abstraction (model) index it was fitted with |
/// | `node` | integer | the tree node it was merged into |
/// | `x`, `y`, `xdot`, `ydot` | float | its first state |
pub const SEGMENTS_COLUMNS: [&str; 13] = [
    "pair",
    "trajectory",
    "id",
    "segment",
    "start",
    "end",
    "steps",
    "model",
    "node",
    "x",
    "y",
    "xdot",
    "ydot",
];

/// Columns of `tree-K.csv` (`experiment pinball-cst`), one row per node of pair K's merged
/// tree: `node` (index), `parent` (its index, empty for a root), `model`, `segments` (members),
/// `steps` (their total), `members` (`chain:segment` pairs separated by spaces).
pub const TREE_COLUMNS: [&str; 6] = ["node", "parent", "model", "segments", "steps", "members"];

/// Columns of `trees.csv` of `experiment pinball-cst`: every pair's `tree-K.csv` rows after the
/// `pair` K.
pub const CST_TREES_COLUMNS: [&str; 7] = [
    "pair", "node", "parent", "model", "segments", "steps", "members",
];

/// Columns of `switches.csv` (`experiment playroom`), one row per commitment or switch of a
/// selection option, sorted by run then episode: `run`, `episode` (task episode, from 0),
/// `option` (its target), `from` (the abstraction before; `differences` at the first
/// commitment), `to`, `correct` (`true` if `to` is the target's pair abstraction), `confidence`
/// (the selection's posterior of `to`), `trajectories` (sample trajectories seen), `resumed`
/// (`true` if the option went back to a policy it had learned in `to` before).
pub const SWITCHES_COLUMNS: [&str; 9] = [
    "run",
    "episode",
    "option",
    "from",
    "to",
    "correct",
    "confidence",
    "trajectories",
    "resumed",
];

/// Columns of `step-tests.csv` (the Playroom experiments): like `tests.csv`, Welch tests over
/// episode windows, of steps instead of returns: `window` (`FIRST-LAST`, 1-based), the
/// conditions `a` and `b`, their runs `n_a`, `n_b`, mean steps and sds, Welch's `t`, `df` and
/// the one-sided p that `a` takes fewer steps (`p_a_fewer`).
pub const STEP_TESTS_COLUMNS: [&str; 12] = [
    "window",
    "a",
    "b",
    "n_a",
    "n_b",
    "mean_steps_a",
    "mean_steps_b",
    "sd_a",
    "sd_b",
    "t",
    "df",
    "p_a_fewer",
];

/// Columns of `demos.csv` (`skillbus demo pinball`), one row per demonstration in the order
/// made (index by index, start by start):
///
/// | column | type | meaning |
/// |---|---|---|
/// | `episode` | integer | the demonstration's number, from 0 |
/// | `id` | text | its trajectory id, `demo-s{start}-{index}` (also its CBOR file's stem) |
/// | `start` | integer | the table's start point, from 0 |
/// | `index` | integer | the demonstration's index at that start, from 0 |
/// | `steps` | integer | primitive steps |
/// | `return` | float | undiscounted return |
/// | `goal` | bool | `true` if it reached the goal |
/// | `wall_seconds` | float | planning time, 3 decimals |
pub const DEMOS_COLUMNS: [&str; 8] = [
    "episode",
    "id",
    "start",
    "index",
    "steps",
    "return",
    "goal",
    "wall_seconds",
];

/// Columns of `task1-episodes.csv` (`experiment redroom`): `run` (from 0), `episode` (from
/// 0), `minutes` — simulated minutes of that learning episode of task 1.
pub const REDROOM_EPISODES_COLUMNS: [&str; 3] = ["run", "episode", "minutes"];

/// Columns of `task1-summary.csv`: per `episode` (from 0), over the runs: `n`, `mean` and `sd`
/// of the minutes, `ci95` (Student-t 95 % half-width).
pub const REDROOM_SUMMARY_COLUMNS: [&str; 5] = ["episode", "n", "mean", "sd", "ci95"];

/// Columns of `sequences.csv`: per `run`, the last learning episode's number of `decisions`
/// and the decisions' names, space-separated (`sequence`).
pub const REDROOM_SEQUENCES_COLUMNS: [&str; 3] = ["run", "decisions", "sequence"];

/// Columns of `skills.csv` (Table 6.1), one row per segment of each demonstration:
///
/// | column | type | meaning |
/// |---|---|---|
/// | `run`, `demo` | integer | the run and its demonstration, from 0 |
/// | `letter` | text | the segment's letter within the demonstration, from `a` |
/// | `abstraction` | text | the abstraction CST chose |
/// | `description` | text | the controllers the segment covers, each with the share of its steps covered |
/// | `start`, `end` | integer | its steps among the demonstration's segmented steps, `start..end` |
pub const REDROOM_SKILLS_COLUMNS: [&str; 7] = [
    "run",
    "demo",
    "letter",
    "abstraction",
    "description",
    "start",
    "end",
];

/// Columns of `task2.csv` (Fig. 6.6): per `run` and `condition` (`innate` controllers only,
/// or acquired `skills`), the simulated `minutes` to the first completion of task 2.
pub const REDROOM_TASK2_COLUMNS: [&str; 3] = ["run", "condition", "minutes"];

/// Columns of `task2-test.csv`: Welch's two-sided test of `a` (innate) against `b` (skills):
/// runs, means and sds of each, `ratio` of the means b/a, `t`, `df`, `p_two_sided`, and
/// `overlap` (`true` when the two samples' ranges overlap).
pub const REDROOM_TASK2_TEST_COLUMNS: [&str; 13] = [
    "a",
    "b",
    "n_a",
    "n_b",
    "mean_a",
    "mean_b",
    "sd_a",
    "sd_b",
    "ratio",
    "t",
    "df",
    "p_two_sided",
    "overlap",
];

/// One row of a per-episode file.
#[derive(Debug, Clone, PartialEq)]
pub struct EpisodeRow {
    pub condition: String,
    pub run: usize,
    pub seed: u64,
    pub episode: u64,
    /// Undiscounted return.
    pub ret: f64,
    pub steps: u64,
    pub options_used: Vec<(String, u32)>,
}

/// Columns of a per-episode file, in order.
pub const EPISODE_COLUMNS: [&str; 7] = [
    "condition",
    "run",
    "seed",
    "episode",
    "return",
    "steps",
    "options",
];

/// Columns of a summary file, in order.
pub const SUMMARY_COLUMNS: [&str; 6] = ["condition", "episode", "n", "mean", "sd", "ci95"];

/// File name of the combined summary.
pub const SUMMARY_FILE: &str = "summary.csv";

/// File name of a condition's per-episode CSV.
#[must_use]
pub fn episodes_file(condition: &str) -> String {
    format!("{condition}.csv")
}

/// Whether `name` can name a condition (and so its file): 1-64 characters of `[A-Za-z0-9_.-]`,
/// not starting with `.`, and not `summary` (the summary file's stem).
#[must_use]
pub fn valid_condition_name(name: &str) -> bool {
    (1..=64).contains(&name.len())
        && !name.starts_with('.')
        && !name.eq_ignore_ascii_case("summary")
        && name
            .bytes()
            .all(|b| b.is_ascii_alphanumeric() || matches!(b, b'_' | b'-' | b'.'))
}

/// Percent-escapes the characters that delimit the `options` column (`%`, `;`, `:`).
fn escape(id: &str) -> String {
    let mut out = String::with_capacity(id.len());
    for ch in id.chars() {
        match ch {
            '%' => out.push_str("%25"),
            ';' => out.push_str("%3B"),
            ':' => out.push_str("%3A"),
            c => out.push(c),
        }
    }
    out
}

/// Undoes [`escape`]; `None` for a malformed escape.
fn unescape(s: &str) -> Option<String> {
    let mut out = String::with_capacity(s.len());
    let mut rest = s;
    while let Some(i) = rest.find('%') {
        out.push_str(&rest[..i]);
        let code = rest.get(i + 1..i + 3)?;
        out.push(match code {
            "25" => '%',
            "3B" | "3b" => ';',
            "3A" | "3a" => ':',
            _ => return None,
        });
        rest = &rest[i + 3..];
    }
    out.push_str(rest);
    Some(out)
}

/// The `options` column for a list of (option id, count): `o1:3;o2:5`.
#[must_use]
pub fn encode_options(options: &[(String, u32)]) -> String {
    options
        .iter()
        .map(|(id, n)| format!("{}:{n}", escape(id)))
        .collect::<Vec<_>>()
        .join(";")
}

/// Parses an `options` column written by [`encode_options`].
///
/// # Errors
/// A message saying which entry is malformed.
pub fn decode_options(s: &str) -> Result<Vec<(String, u32)>, String> {
    if s.is_empty() {
        return Ok(Vec::new());
    }
    s.split(';')
        .map(|entry| {
            let (id, n) = entry
                .split_once(':')
                .ok_or_else(|| format!("option entry {entry:?} is not id:count"))?;
            let id = unescape(id).ok_or_else(|| format!("bad %-escape in option id {id:?}"))?;
            let n = n
                .parse::<u32>()
                .map_err(|_| format!("option count {n:?} is not a non-negative integer"))?;
            Ok((id, n))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn options_column_examples() {
        let o = vec![("o1".to_owned(), 3), ("o2".to_owned(), 5)];
        assert_eq!(encode_options(&o), "o1:3;o2:5");
        assert_eq!(decode_options("o1:3;o2:5").unwrap(), o);
        assert_eq!(encode_options(&[]), "");
        assert_eq!(decode_options("").unwrap(), vec![]);
        let odd = vec![("a;b:c%".to_owned(), 1)];
        assert_eq!(encode_options(&odd), "a%3Bb%3Ac%25:1");
        assert_eq!(decode_options("a%3Bb%3Ac%25:1").unwrap(), odd);
    }

    #[test]
    fn malformed_options_are_errors() {
        assert!(decode_options("o1").unwrap_err().contains("id:count"));
        assert!(decode_options("o1:x").unwrap_err().contains("count"));
        assert!(decode_options("o1:-1").is_err());
        assert!(decode_options("o%zz:1").unwrap_err().contains("escape"));
        assert!(decode_options("o%2").is_err());
    }

    #[test]
    fn condition_names() {
        for ok in ["flat", "skill-chaining", "given_options.v2", "A1"] {
            assert!(valid_condition_name(ok), "{ok}");
        }
        let long = "x".repeat(65);
        for bad in [
            "",
            ".hidden",
            "a/b",
            "a b",
            "summary",
            "Summary",
            "é",
            long.as_str(),
        ] {
            assert!(!valid_condition_name(bad), "{bad}");
        }
    }

    proptest! {
        #[test]
        fn options_round_trip(opts in prop::collection::vec(("\\PC{0,12}", any::<u32>()), 0..6)) {
            prop_assert_eq!(decode_options(&encode_options(&opts)).unwrap(), opts);
        }
    }
}
