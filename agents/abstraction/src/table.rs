//! The text form of a selection reply (`skillbus abstraction select`): one line per
//! abstraction, most probable first, then the choice.

use std::fmt::Write;

use skillbus_wire::msg::SelectionReply;

/// One line after each streamed trajectory.
pub fn progress(r: &SelectionReply) -> String {
    let name = r.chosen_score().map_or("?", |s| s.name.as_str());
    format!(
        "after {} trajectories ({} samples): {name} at {:.4}",
        r.trajectories, r.samples, r.confidence
    )
}

/// The ranking table, the choice and its initial weights.
pub fn render(r: &SelectionReply) -> String {
    let mut order: Vec<usize> = (0..r.scores.len()).collect();
    let bic = |i: usize| {
        r.scores[i]
            .fit
            .as_ref()
            .map_or(f64::NEG_INFINITY, |f| f.bic)
    };
    order.sort_by(|&a, &b| {
        r.scores[b]
            .log_posterior
            .total_cmp(&r.scores[a].log_posterior)
            .then(bic(b).total_cmp(&bic(a)))
            .then(a.cmp(&b))
    });
    let width = r
        .scores
        .iter()
        .map(|s| s.name.len())
        .max()
        .unwrap_or(0)
        .max(11);
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{:>4}  {:<width$}  {:>8}  {:>14}  {:>14}  {:>12}  {:>10}",
        "rank", "abstraction", "features", "BIC", "log-lik", "error", "posterior"
    );
    for (rank, &i) in order.iter().enumerate() {
        let s = &r.scores[i];
        let mark = if i as u64 == r.chosen { "*" } else { " " };
        match &s.fit {
            Ok(f) => {
                let _ = writeln!(
                    out,
                    "{:>3}{mark}  {:<width$}  {:>8}  {:>14.3}  {:>14.3}  {:>12.5e}  {:>10.4e}",
                    rank + 1,
                    s.name,
                    s.features,
                    f.bic,
                    f.log_likelihood,
                    f.error,
                    s.posterior
                );
            }
            Err(why) => {
                let _ = writeln!(
                    out,
                    "{:>3}{mark}  {:<width$}  {:>8}  not fitted: {why}",
                    rank + 1,
                    s.name,
                    s.features
                );
            }
        }
    }
    let chosen = r.chosen_score().map_or("?", |s| s.name.as_str());
    let _ = writeln!(
        out,
        "chosen: {chosen} (confidence {:.6}) from {} trajectories, {} samples; initial V: {} weights, {:?} order {} over {} inputs; answered by {}",
        r.confidence,
        r.trajectories,
        r.samples,
        r.initial.weights.len(),
        r.initial.fourier.kind,
        r.initial.fourier.order,
        r.initial.inputs,
        r.service
    );
    out
}
