//! Selection accuracy (seed §4.3, Fig. 4.5–4.7): sample trajectories fed to a [`Selector`] one
//! at a time, and after each one whether the choice is the correct abstraction and the posterior
//! the selector gives the correct one; many such runs summarised per trajectory count into the
//! fraction of correct selections (with a Wilson 95 % interval) and the mean posterior of the
//! correct abstraction ("mean selection confidence for the correct abstraction", Fig. 4.7).

use skillbus_stats::summarize;
use skillbus_wire::msg::Trajectory;

use crate::error::SelectError;
use crate::selector::Selector;

/// z_{0.975}, the two-sided 95 % normal quantile.
const Z95: f64 = 1.959_963_984_540_054;

/// The selection after the first k trajectories of one run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurvePoint {
    /// k, the trajectories seen so far (from 1).
    pub trajectories: usize,
    /// m, their samples.
    pub samples: u64,
    /// Library index of the chosen (MAP) abstraction.
    pub chosen: usize,
    /// The chosen abstraction is the correct one.
    pub correct: bool,
    /// The posterior of the chosen abstraction (the selection's confidence).
    pub confidence: f64,
    /// The posterior of the correct abstraction (what Fig. 4.7 averages).
    pub correct_posterior: f64,
}

/// The selection `selector` makes now, judged against library index `correct`.
///
/// # Errors
/// As [`Selector::rank`]; [`SelectError::Dimension`] when `correct` is not a library index.
pub fn score(selector: &Selector, correct: usize) -> Result<CurvePoint, SelectError> {
    if correct >= selector.len() {
        return Err(SelectError::Dimension {
            what: "index of the correct abstraction".to_owned(),
            got: correct,
            expected: selector.len(),
        });
    }
    let ranking = selector.rank()?;
    let chosen = ranking.best();
    Ok(CurvePoint {
        trajectories: selector.trajectories() as usize,
        samples: selector.samples(),
        chosen,
        correct: chosen == correct,
        confidence: ranking.confidence(),
        correct_posterior: ranking.entries[correct].posterior,
    })
}

/// Feeds `trajectories` to `selector` one by one and scores the selection after each.
///
/// # Errors
/// As [`Selector::observe_trajectory`] and [`score`].
pub fn selection_curve<'a>(
    selector: &mut Selector,
    correct: usize,
    trajectories: impl IntoIterator<Item = &'a Trajectory>,
) -> Result<Vec<CurvePoint>, SelectError> {
    trajectories
        .into_iter()
        .map(|t| {
            selector.observe_trajectory(t)?;
            score(selector, correct)
        })
        .collect()
}

/// Many runs at one trajectory count k.
#[derive(Debug, Clone, PartialEq)]
pub struct AccuracyRow {
    /// k.
    pub trajectories: usize,
    /// Runs that reached k trajectories.
    pub runs: usize,
    /// Runs whose selection after k trajectories was correct.
    pub correct: usize,
    /// `correct / runs`.
    pub fraction: f64,
    /// Wilson score 95 % interval of the fraction.
    pub lo95: f64,
    pub hi95: f64,
    /// Mean posterior of the correct abstraction.
    pub mean_correct_posterior: f64,
    /// Half-width of its 95 % t interval (`NaN` for fewer than two runs).
    pub correct_posterior_ci95: f64,
    /// Mean posterior of the chosen abstraction.
    pub mean_confidence: f64,
    /// Mean m (samples in the first k trajectories).
    pub mean_samples: f64,
    /// How often each abstraction (library order) was chosen.
    pub chosen: Vec<usize>,
}

/// One row per trajectory count, from k = 1 up to the longest curve, over a library of
/// `library` abstractions; `curves` holds one curve per run.
#[must_use]
pub fn summarize_curves(curves: &[Vec<CurvePoint>], library: usize) -> Vec<AccuracyRow> {
    let longest = curves.iter().map(Vec::len).max().unwrap_or(0);
    (0..longest)
        .map(|i| {
            let at: Vec<&CurvePoint> = curves.iter().filter_map(|c| c.get(i)).collect();
            let runs = at.len();
            let correct = at.iter().filter(|p| p.correct).count();
            let (lo95, hi95) = wilson_interval(correct, runs);
            let posterior: Vec<f64> = at.iter().map(|p| p.correct_posterior).collect();
            let post = summarize(&posterior);
            let mean =
                |f: &dyn Fn(&CurvePoint) -> f64| at.iter().map(|p| f(p)).sum::<f64>() / runs as f64;
            let mut chosen = vec![0; library];
            for p in &at {
                if let Some(c) = chosen.get_mut(p.chosen) {
                    *c += 1;
                }
            }
            AccuracyRow {
                trajectories: i + 1,
                runs,
                correct,
                fraction: correct as f64 / runs as f64,
                lo95,
                hi95,
                mean_correct_posterior: post.mean,
                correct_posterior_ci95: post.ci95,
                mean_confidence: mean(&|p| p.confidence),
                mean_samples: mean(&|p| p.samples as f64),
                chosen,
            }
        })
        .collect()
}

/// The Wilson score 95 % interval of a proportion of `successes` in `n` trials
/// (`(NaN, NaN)` for n = 0). Unlike the normal (Wald) interval it does not collapse to a
/// point at 0 or 1: 100 successes in 100 give [0.963, 1].
#[must_use]
pub fn wilson_interval(successes: usize, n: usize) -> (f64, f64) {
    if n == 0 {
        return (f64::NAN, f64::NAN);
    }
    let (s, n) = (successes.min(n) as f64, n as f64);
    let p = s / n;
    let z2 = Z95 * Z95;
    let centre = (p + z2 / (2.0 * n)) / (1.0 + z2 / n);
    let half = Z95 / (1.0 + z2 / n) * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt();
    ((centre - half).max(0.0), (centre + half).min(1.0))
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::config::SelectorConfig;
    use skillbus_wire::msg::{Abstraction, Action, FourierKind, FourierSpec, StateFeature};

    fn abstraction(name: &str, var: u32) -> Abstraction {
        Abstraction {
            name: name.to_owned(),
            features: vec![StateFeature::Var(var)],
            bounds: vec![(0.0, 1.0)],
            actions: None,
            fourier: FourierSpec {
                order: 2,
                kind: FourierKind::Full,
            },
        }
    }

    /// A walk of `len` steps toward 0 along variable 0 (the return is −(steps left), a
    /// function of variable 0 alone), while variable 1 takes values unrelated to it.
    fn walk(len: usize, noise: &mut impl FnMut() -> f64) -> Trajectory {
        let states: Vec<Vec<f64>> = (0..=len)
            .map(|k| vec![(len - k) as f64 / 40.0, noise()])
            .collect();
        Trajectory {
            id: String::new(),
            source: "test".into(),
            env: "test".into(),
            states,
            actions: vec![Action::Discrete(0); len],
            rewards: vec![-1.0; len],
            terminal: true,
            modes: vec![],
        }
    }

    #[test]
    fn an_identifiable_abstraction_is_always_chosen_with_growing_confidence() {
        use rand::{Rng, SeedableRng};
        let library = vec![abstraction("noise", 1), abstraction("distance", 0)];
        let mut curves = Vec::new();
        for run in 0..5u64 {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(run);
            let mut noise = || rng.random::<f64>();
            let trajectories: Vec<Trajectory> = (0..4)
                .map(|k| walk(10 + 7 * k + run as usize, &mut noise))
                .collect();
            let mut sel = Selector::new(&library, 2, 1, SelectorConfig::default()).unwrap();
            let curve = selection_curve(&mut sel, 1, &trajectories).unwrap();
            assert_eq!(curve.len(), 4);
            assert_eq!(curve[3].trajectories, 4);
            assert_eq!(
                curve[3].samples,
                (0..4).map(|k| 10 + 7 * k + run).sum::<u64>()
            );
            curves.push(curve);
        }
        let rows = summarize_curves(&curves, 2);
        assert_eq!(rows.len(), 4);
        for r in &rows {
            assert_eq!((r.runs, r.correct, r.fraction), (5, 5, 1.0), "{r:?}");
            assert_eq!(r.chosen, [0, 5]);
            assert!(r.mean_correct_posterior > 0.99, "{r:?}");
            assert_eq!(r.mean_confidence, r.mean_correct_posterior);
            assert!(r.lo95 < 1.0 && r.hi95 == 1.0);
        }
        assert!(rows[3].mean_correct_posterior >= rows[0].mean_correct_posterior);
        assert!(rows[3].mean_samples > rows[0].mean_samples);
    }

    #[test]
    fn a_wrong_choice_counts_against_the_fraction() {
        // Judged against the noise abstraction, the same runs are all wrong.
        let library = vec![abstraction("noise", 1), abstraction("distance", 0)];
        let mut x = 0.0;
        let mut noise = || {
            x = (x + 0.618_033_988_7) % 1.0;
            x
        };
        let trajectories: Vec<Trajectory> = (0..3).map(|k| walk(12 + 5 * k, &mut noise)).collect();
        let mut sel = Selector::new(&library, 2, 1, SelectorConfig::default()).unwrap();
        let curve = selection_curve(&mut sel, 0, &trajectories).unwrap();
        assert!(curve.iter().all(|p| !p.correct && p.chosen == 1));
        assert!(curve.iter().all(|p| p.correct_posterior < 0.01));
        let rows = summarize_curves(&[curve], 2);
        assert!(rows.iter().all(|r| r.fraction == 0.0 && r.lo95 == 0.0));
        assert!(matches!(
            score(&sel, 2),
            Err(SelectError::Dimension { got: 2, .. })
        ));
    }

    #[test]
    fn wilson_interval_matches_known_values() {
        // Wilson (1927); e.g. 8 of 10: [0.4902, 0.9433]; 100 of 100: [0.9630, 1].
        let (lo, hi) = wilson_interval(8, 10);
        assert!(
            (lo - 0.4902).abs() < 1e-4 && (hi - 0.9433).abs() < 1e-4,
            "{lo} {hi}"
        );
        let (lo, hi) = wilson_interval(100, 100);
        assert!((lo - 0.9630).abs() < 1e-4 && hi == 1.0, "{lo}");
        let (lo, hi) = wilson_interval(0, 20);
        assert!(lo == 0.0 && (hi - 0.1611).abs() < 1e-4, "{hi}");
        assert!(wilson_interval(0, 0).0.is_nan());
    }

    #[test]
    fn shorter_curves_drop_out_of_later_rows() {
        let p = |k: usize, correct: bool| CurvePoint {
            trajectories: k,
            samples: 10 * k as u64,
            chosen: usize::from(!correct),
            correct,
            confidence: 0.9,
            correct_posterior: if correct { 0.9 } else { 0.1 },
        };
        let rows = summarize_curves(&[vec![p(1, true), p(2, true)], vec![p(1, false)]], 2);
        assert_eq!(rows.len(), 2);
        assert_eq!((rows[0].runs, rows[0].correct), (2, 1));
        assert!((rows[0].mean_correct_posterior - 0.5).abs() < 1e-12);
        assert_eq!(rows[0].chosen, [1, 1]);
        assert_eq!((rows[1].runs, rows[1].correct), (1, 1));
        assert!(rows[1].correct_posterior_ci95.is_nan());
    }
}
