//! Figures of the selection experiments: fraction of correct selections against the number of
//! sample trajectories for a sweep of ρ or of basis orders (seed Fig. 4.5, 4.6), and the mean
//! posterior of the correct abstraction next to the fraction correct (Fig. 4.7).
//!
//! The fraction's 95 % interval (Wilson) is asymmetric near 0 and 1, which the curves' symmetric
//! band cannot show, so accuracy curves have no band (the interval is in `accuracy.csv`); the
//! mean posterior has its t interval as a band.

use std::path::Path;

use super::Result;
use crate::Context;
use skillbus_dashboards::figures::{self, CURVES_SIZE, Corner, Curve, CurvePoint, LearningCurves};

use super::abstraction_selection::ConditionSummary;

fn curve(name: String, c: &ConditionSummary, confidence: bool) -> Curve {
    Curve {
        name,
        points: c
            .rows
            .iter()
            .map(|r| CurvePoint {
                episode: r.trajectories as f64,
                mean: if confidence {
                    r.mean_correct_posterior
                } else {
                    r.fraction
                },
                ci: if confidence {
                    r.correct_posterior_ci95
                } else {
                    f64::NAN
                },
            })
            .collect(),
    }
}

fn save(fig: LearningCurves, path: &Path) -> Result<()> {
    figures::save(&fig, path, CURVES_SIZE).with_context(|| format!("drawing {}", path.display()))
}

/// Fraction correct per k, one curve per condition of `sweep`, labelled by `label`.
pub fn draw_sweep(
    sweep: &[&ConditionSummary],
    title: &str,
    label: &dyn Fn(&ConditionSummary) -> String,
    path: &Path,
) -> Result<()> {
    save(
        LearningCurves {
            title: Some(title.to_owned()),
            x_label: "sample trajectories".to_owned(),
            y_label: "fraction of correct selections".to_owned(),
            legend: Corner::LowerRight,
            curves: sweep.iter().map(|c| curve(label(c), c, false)).collect(),
        },
        path,
    )
}

/// Mean posterior of the correct abstraction (with its 95 % band) and the fraction correct,
/// per policy (and per sample count when `by_count`).
pub fn draw_confidence(summaries: &[ConditionSummary], by_count: bool, path: &Path) -> Result<()> {
    let mut curves = Vec::new();
    for c in summaries {
        let p = if by_count {
            format!("{} ({})", c.setting.policy.name(), c.setting.count)
        } else {
            c.setting.policy.name().to_owned()
        };
        curves.push(curve(format!("{p}: mean confidence"), c, true));
        curves.push(curve(format!("{p}: fraction correct"), c, false));
    }
    let s = summaries.first().map(|c| c.setting);
    let title = s.map_or_else(String::new, |s| {
        format!(
            "confidence in the correct abstraction, rho = {}, order {}",
            s.rho, s.order
        )
    });
    save(
        LearningCurves {
            title: Some(title),
            x_label: "sample trajectories".to_owned(),
            y_label: "posterior of the correct abstraction".to_owned(),
            legend: Corner::LowerRight,
            curves,
        },
        path,
    )
}
