//! `tests.csv`, the window-by-window comparisons of two conditions (`compare_windows`): its
//! columns, one row per comparison, and the line printed for it. `skillbus compare` and every
//! experiment that tests its conditions write it with these functions.

use crate::WindowTest;

/// The header of `tests.csv`.
pub const TESTS_HEADER: &str = "window,a,b,n_a,n_b,mean_a,mean_b,sd_a,sd_b,t,df,p_a_greater,pairs,mean_diff,paired_t,paired_p_a_greater,signed_rank_p_a_greater,spread_p_a_smaller\n";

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

/// One comparison as a `tests.csv` row (the paired columns empty when the seeds differ).
pub fn test_row(a: &str, b: &str, t: &WindowTest) -> String {
    let paired = t.paired.map_or(",,,,".to_owned(), |p| {
        let ranks = p
            .signed_rank_p_greater
            .map_or(String::new(), |q| q.to_string());
        format!("{},{},{},{},{ranks}", p.n, p.mean_diff, p.t, p.p_greater)
    });
    format!(
        "{}-{},{a},{b},{},{},{},{},{},{},{},{},{},{paired},{}\n",
        t.window.start + 1,
        t.window.end,
        t.a.n,
        t.b.n,
        t.a.mean,
        t.b.mean,
        t.a.sd,
        t.b.sd,
        t.test.t,
        t.test.df,
        t.test.p_greater,
        t.spread.p_greater
    )
}
