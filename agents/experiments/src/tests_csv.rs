//! `tests.csv`, the window-by-window comparisons of two conditions (`compare_windows`): its
//! columns, one row per comparison, and the line printed for it. `skillbus compare` and every
//! experiment that tests its conditions write it with these functions.

use crate::WindowTest;

/// The columns of `tests.csv`: the window (`FIRST-LAST`, 1-based, inclusive), the conditions'
/// names `a` and `b`, each one's runs, mean and sd over the window, Welch's t, df and one-sided
/// p that `a` returns more; then, when the runs share seeds, the pairs, the mean difference,
/// the paired t and its p, and the signed-rank p (empty otherwise); and Brown–Forsythe's p that
/// `a`'s returns spread less. Written through [`crate::CsvText`].
pub const TESTS_COLUMNS: [&str; 18] = [
    "window",
    "a",
    "b",
    "n_a",
    "n_b",
    "mean_a",
    "mean_b",
    "sd_a",
    "sd_b",
    "t",
    "df",
    "p_a_greater",
    "pairs",
    "mean_diff",
    "paired_t",
    "paired_p_a_greater",
    "signed_rank_p_a_greater",
    "spread_p_a_smaller",
];

/// One comparison as a printed line.
pub fn test_line(a: &str, b: &str, t: &WindowTest) -> String {
    let paired = t.paired.map_or(String::new(), |p| {
        let ranks = p
            .signed_rank_p_greater
            .map_or(String::new(), |q| format!(", signed-rank p = {q:.2e}"));
        format!(
            "; paired over {} seeds: difference {:.0} (sd {:.0}), t = {:.2}, one-sided p = {:.2e}{ranks}",
            p.n, p.mean_diff, p.sd_diff, p.t, p.p_greater
        )
    });
    format!(
        "episodes {}-{}: {a} {:.0} (sd {:.0}) vs {b} {:.0} (sd {:.0}): Welch t = {:.2}, df = {:.1}, one-sided p = {:.2e}{paired}; smaller spread p = {:.2e}",
        t.window.start + 1,
        t.window.end,
        t.a.mean,
        t.a.sd,
        t.b.mean,
        t.b.sd,
        t.test.t,
        t.test.df,
        t.test.p_greater,
        t.spread.p_greater
    )
}

/// One comparison as the fields of a `tests.csv` row (the paired ones empty when the seeds
/// differ).
pub fn test_row(a: &str, b: &str, t: &WindowTest) -> Vec<String> {
    let mut row = vec![
        format!("{}-{}", t.window.start + 1, t.window.end),
        a.to_owned(),
        b.to_owned(),
        t.a.n.to_string(),
        t.b.n.to_string(),
        t.a.mean.to_string(),
        t.b.mean.to_string(),
        t.a.sd.to_string(),
        t.b.sd.to_string(),
        t.test.t.to_string(),
        t.test.df.to_string(),
        t.test.p_greater.to_string(),
    ];
    match t.paired {
        Some(p) => row.extend([
            p.n.to_string(),
            p.mean_diff.to_string(),
            p.t.to_string(),
            p.p_greater.to_string(),
            p.signed_rank_p_greater
                .map_or(String::new(), |q| q.to_string()),
        ]),
        None => row.extend(std::iter::repeat_n(String::new(), 5)),
    }
    row.push(t.spread.p_greater.to_string());
    row
}
