//! The harness's CSV formats: file names, column names, and the encoding of option usage.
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
