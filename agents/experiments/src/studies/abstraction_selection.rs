//! `skillbus experiment abstraction-accuracy` and `… abstraction-confidence`: how often
//! abstraction selection picks the correct abstraction of a Continuous Playroom option, and
//! with what posterior, as sample trajectories accumulate (seed §4.3, Fig. 4.5, 4.6, 4.7).
//!
//! A condition is a sample policy (optimal or random), a ρ and a selection basis order. Run r
//! of every condition learns the option target r mod 15 (so 100 runs cover every target six or
//! seven times), draws its trajectories from its run seed (the same trajectories for every
//! condition of one policy) and feeds them one at a time to one [`Selector`] over the 17
//! abstractions; after each, the selection is correct when it is the target's pair abstraction.
//! Every trajectory starts from a fresh random layout; random-policy ones are cut at
//! `--max-steps` (counted in the `cut` column). The harness runs the (condition, run) pairs in
//! parallel; its per-episode record is one trajectory (return = 1 when the selection after it is
//! correct, steps = its length).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;

use super::Result;
use crate::format::{ACCURACY_COLUMNS, CHOICES_COLUMNS, SELECTION_RUNS_COLUMNS};
use crate::{Condition, EpisodeRecord, HarnessConfig, Progress, RunContext};
use crate::{Context, CsvText, ExperimentError};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use skillbus_abstraction::accuracy::{AccuracyRow, CurvePoint, score, summarize_curves};
use skillbus_abstraction::{DEFAULT_GAMMA, SampleCount, Selector, SelectorConfig};
use skillbus_sim::playroom::{
    NUM_ACTIONS, OptionTarget, STATE_DIM, SamplePolicy, abstraction_library, option_trajectory,
};
use skillbus_wire::msg::Abstraction;

use super::abstraction_figures::{draw_confidence, draw_sweep};

/// What both selection experiments share.
#[derive(Debug, Clone)]
pub struct Selection {
    /// Independent runs per condition (the seed averages over 100).
    pub runs: usize,
    /// Sample trajectories per run (the selection is scored after each).
    pub trajectories: usize,
    /// Base seed every run's seed is derived from.
    pub seed: u64,
    /// Worker threads (`None`: one per core).
    pub threads: Option<usize>,
    pub progress: Progress,
    pub out: PathBuf,
    /// Sample policies.
    pub policies: Vec<SamplePolicy>,
    /// Step cap of one sample trajectory; a random-policy trajectory still short of its target
    /// then ends there (an optimal one never needs more than 42 steps).
    pub max_steps: usize,
    /// Regularisation η of w = (A + ηI)⁻¹b (seed §4.2.2).
    pub eta: f64,
    /// Abstractions left out of the library.
    pub exclude: Vec<String>,
    /// Sample sizes n of the likelihood and the BIC penalty to compare (every other condition
    /// is run once per count, on the same trajectories).
    pub sample_counts: Vec<SampleCount>,
}

impl Selection {
    /// `-COUNT` after file names and labels when several counts are compared, else nothing.
    pub fn count_suffix(&self, count: SampleCount) -> String {
        if self.sample_counts.len() > 1 {
            format!("-{count}")
        } else {
            String::new()
        }
    }
}

/// Fig. 4.5 and 4.6: accuracy against the number of trajectories, over ρ at one order and
/// over orders at one ρ.
#[derive(Debug, Clone)]
pub struct AccuracyStudy {
    pub common: Selection,
    /// The ρ values of the ρ sweep, at order `order`.
    pub rhos: Vec<f64>,
    /// The basis orders of the order sweep, at ρ = `rho`.
    pub orders: Vec<u32>,
    pub rho: f64,
    pub order: u32,
}

/// Fig. 4.7: the mean confidence in the correct abstraction.
#[derive(Debug, Clone)]
pub struct ConfidenceStudy {
    pub common: Selection,
    pub rho: f64,
    /// Selection basis order.
    pub order: u32,
}

/// One condition of a selection experiment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Setting {
    pub policy: SamplePolicy,
    pub rho: f64,
    pub order: u32,
    pub count: SampleCount,
}

impl Setting {
    /// `POLICY-rhoRHO-oORDER`, then `-COUNT` unless the count is the default one.
    pub fn name(&self) -> String {
        let count = if self.count == SampleCount::default() {
            String::new()
        } else {
            format!("-{}", self.count)
        };
        format!(
            "{}-rho{}-o{}{count}",
            self.policy.name(),
            self.rho,
            self.order
        )
    }
}

/// One run of one condition: the target and the selection after each trajectory.
#[derive(Debug, Clone)]
struct RunCurve {
    run: usize,
    seed: u64,
    target: String,
    points: Vec<CurvePoint>,
    steps: Vec<usize>,
    cut: Vec<bool>,
}

/// One condition's summary, with how many of its k-th trajectories were cut.
#[derive(Debug, Clone)]
pub struct ConditionSummary {
    pub setting: Setting,
    pub rows: Vec<AccuracyRow>,
    pub cut: Vec<usize>,
}

/// Runs the accuracy study, writes its CSVs and figures into `common.out`; returns the lines
/// to print.
///
/// # Errors
/// No conditions, an unknown excluded abstraction, a failed run or an unwritable file.
pub fn abstraction_accuracy(a: &AccuracyStudy) -> Result<Vec<String>> {
    let mut settings = Vec::new();
    for &p in &a.common.policies {
        let policy = p;
        let sweep = a.rhos.iter().map(|&rho| (rho, a.order));
        let orders = a.orders.iter().map(|&order| (a.rho, order));
        for (rho, order) in sweep.chain(orders) {
            for &count in &a.common.sample_counts {
                let s = Setting {
                    policy,
                    rho,
                    order,
                    count,
                };
                if !settings.contains(&s) {
                    settings.push(s);
                }
            }
        }
    }
    let out = &a.common.out;
    let (summaries, mut lines) = run_selection(&a.common, &settings, out)?;
    let mut files = Vec::new();
    let figures = a
        .common
        .policies
        .iter()
        .flat_map(|&p| a.common.sample_counts.iter().map(move |&c| (p, c)));
    for (policy, count) in figures {
        let pick = |f: &dyn Fn(&Setting) -> bool| -> Vec<&ConditionSummary> {
            summaries
                .iter()
                .filter(|c| c.setting.policy == policy && c.setting.count == count && f(&c.setting))
                .collect()
        };
        let suffix = a.common.count_suffix(count);
        let rho_sweep = pick(&|s| s.order == a.order && a.rhos.contains(&s.rho));
        let order_sweep = pick(&|s| s.rho == a.rho && a.orders.contains(&s.order));
        let title = |what: &str| {
            format!(
                "selection accuracy, {} trajectories, {what}{}",
                policy.name(),
                if suffix.is_empty() {
                    String::new()
                } else {
                    format!(", n = {count}")
                }
            )
        };
        let rho_path = out.join(format!("accuracy-rho-{}{suffix}.png", policy.name()));
        let label = |c: &ConditionSummary| format!("rho = {}", c.setting.rho);
        draw_sweep(
            &rho_sweep,
            &title(&format!("order {}", a.order)),
            &label,
            &rho_path,
        )?;
        let order_path = out.join(format!("accuracy-order-{}{suffix}.png", policy.name()));
        let label = |c: &ConditionSummary| format!("order {}", c.setting.order);
        draw_sweep(
            &order_sweep,
            &title(&format!("rho = {}", a.rho)),
            &label,
            &order_path,
        )?;
        files.extend([rho_path, order_path]);
    }
    lines.extend(report(&summaries, files));
    Ok(lines)
}

/// Runs the confidence study, writes its CSVs and figure into `common.out`; returns the lines
/// to print.
///
/// # Errors
/// As [`abstraction_accuracy`].
pub fn abstraction_confidence(a: &ConfidenceStudy) -> Result<Vec<String>> {
    let settings: Vec<Setting> = a
        .common
        .policies
        .iter()
        .flat_map(|&p| {
            a.common.sample_counts.iter().map(move |&count| Setting {
                policy: p,
                rho: a.rho,
                order: a.order,
                count,
            })
        })
        .collect();
    let out = &a.common.out;
    let (summaries, mut lines) = run_selection(&a.common, &settings, out)?;
    let path = out.join("confidence.png");
    draw_confidence(&summaries, a.common.sample_counts.len() > 1, &path)?;
    lines.extend(report(&summaries, vec![path]));
    Ok(lines)
}

/// Runs every setting, writes `accuracy.csv`, `choices.csv` and `runs.csv` into `out`; returns
/// the summaries and the lines to print (the wall time, the files).
fn run_selection(
    a: &Selection,
    settings: &[Setting],
    out: &Path,
) -> Result<(Vec<ConditionSummary>, Vec<String>)> {
    if a.policies.is_empty() || settings.is_empty() {
        return Err(ExperimentError::Invalid("no condition to run".into()));
    }
    let mut library = abstraction_library();
    for name in &a.exclude {
        let Some(i) = library.iter().position(|x| &x.name == name) else {
            return Err(ExperimentError::Invalid(format!(
                "--exclude {name}: no such abstraction in the Playroom library"
            )));
        };
        if OptionTarget::all().iter().any(|t| &t.name() == name) {
            return Err(ExperimentError::Invalid(format!(
                "--exclude {name}: an option target's own abstraction cannot be left out"
            )));
        }
        library.remove(i);
    }
    let targets = OptionTarget::all();
    // One harness condition per (policy, ρ, order): its selector scores every sample count
    // of `settings` on the same statistics.
    let mut groups: Vec<(Setting, Vec<(usize, SampleCount)>)> = Vec::new();
    for (i, s) in settings.iter().enumerate() {
        let key = Setting {
            count: SampleCount::Samples,
            ..*s
        };
        match groups.iter_mut().find(|(k, _)| *k == key) {
            Some((_, counts)) => counts.push((i, s.count)),
            None => groups.push((key, vec![(i, s.count)])),
        }
    }
    let curves: Mutex<Vec<(usize, RunCurve)>> = Mutex::new(Vec::new());
    let conditions: Vec<Condition<'_>> = groups
        .iter()
        .map(|(s, counts)| {
            let (library, targets, curves) = (&library, &targets, &curves);
            let (s, eta, max_steps) = (*s, a.eta, a.max_steps);
            let name = if counts.len() == 1 {
                settings[counts[0].0].name()
            } else {
                s.name()
            };
            Condition::from_fn(
                name,
                move |ctx: RunContext, emit: &mut dyn FnMut(EpisodeRecord)| {
                    let runs = run_one(library, targets, s, counts, eta, max_steps, ctx, emit)?;
                    curves
                        .lock()
                        .map_err(|_| ExperimentError::Invalid("a run panicked".into()))?
                        .extend(runs);
                    Ok::<(), ExperimentError>(())
                },
            )
        })
        .collect();
    let cfg = HarnessConfig::new(a.runs, a.trajectories)
        .base_seed(a.seed)
        .threads(a.threads)
        .progress(a.progress);
    let started = Instant::now();
    crate::run_experiment(&conditions, &cfg)?;
    let elapsed = started.elapsed().as_secs_f64();
    drop(conditions);
    let mut curves = curves
        .into_inner()
        .map_err(|_| ExperimentError::Invalid("a run panicked".into()))?;
    curves.sort_by_key(|(i, c)| (*i, c.run));
    let summaries: Vec<ConditionSummary> = settings
        .iter()
        .enumerate()
        .map(|(i, &setting)| {
            let runs: Vec<&RunCurve> = curves
                .iter()
                .filter(|(j, _)| *j == i)
                .map(|(_, c)| c)
                .collect();
            let points: Vec<Vec<CurvePoint>> = runs.iter().map(|c| c.points.clone()).collect();
            let rows = summarize_curves(&points, library.len());
            let cut = (0..rows.len())
                .map(|k| runs.iter().filter(|c| c.cut.get(k) == Some(&true)).count())
                .collect();
            ConditionSummary { setting, rows, cut }
        })
        .collect();
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    write_file(&out.join("accuracy.csv"), &accuracy_csv(&summaries)?)?;
    write_file(
        &out.join("choices.csv"),
        &choices_csv(&summaries, &library)?,
    )?;
    write_file(
        &out.join("runs.csv"),
        &runs_csv(settings, &curves, &library)?,
    )?;
    let samples: f64 = summaries
        .iter()
        .filter_map(|c| c.rows.last())
        .map(|r| r.mean_samples * r.runs as f64)
        .sum();
    let mut lines = vec![format!(
        "{} conditions × {} runs × {} trajectories in {elapsed:.1} s ({samples:.0} samples)",
        settings.len(),
        a.runs,
        a.trajectories
    )];
    for name in ["accuracy.csv", "choices.csv", "runs.csv"] {
        lines.push(format!("wrote {}", out.join(name).display()));
    }
    Ok((summaries, lines))
}

/// One run of setting `s` (policy, ρ, order) scored with every sample count of `counts`
/// (setting index, count): target `run mod 15`, trajectories from the run's seed. The harness
/// record of a trajectory is the first count's selection.
#[allow(clippy::too_many_arguments)]
fn run_one(
    library: &[Abstraction],
    targets: &[OptionTarget],
    s: Setting,
    counts: &[(usize, SampleCount)],
    eta: f64,
    max_steps: usize,
    ctx: RunContext,
    emit: &mut dyn FnMut(EpisodeRecord),
) -> Result<Vec<(usize, RunCurve)>> {
    let target = targets[ctx.run % targets.len()];
    let correct = library
        .iter()
        .position(|a| a.name == target.name())
        .ok_or_else(|| {
            ExperimentError::Invalid(format!(
                "no abstraction named {} in the library",
                target.name()
            ))
        })?;
    let config = SelectorConfig {
        gamma: DEFAULT_GAMMA,
        rho: s.rho,
        eta,
        selection_order: Some(s.order),
        seed: ctx.seed,
        sample_count: SampleCount::Samples,
    };
    let mut selector = Selector::new(library, STATE_DIM, NUM_ACTIONS, config)?;
    let mut rng = ChaCha8Rng::seed_from_u64(ctx.seed);
    let mut curves: Vec<(usize, RunCurve)> = counts
        .iter()
        .map(|&(i, _)| {
            let curve = RunCurve {
                run: ctx.run,
                seed: ctx.seed,
                target: target.name(),
                points: Vec::with_capacity(ctx.episodes),
                steps: Vec::with_capacity(ctx.episodes),
                cut: Vec::with_capacity(ctx.episodes),
            };
            (i, curve)
        })
        .collect();
    for _ in 0..ctx.episodes {
        let t = option_trajectory(&mut rng, target, s.policy, max_steps);
        selector.observe_trajectory(&t)?;
        for (j, (&(_, count), (_, curve))) in counts.iter().zip(curves.iter_mut()).enumerate() {
            selector.set_sample_count(count);
            let p = score(&selector, correct)?;
            if j == 0 {
                emit(EpisodeRecord::new(
                    f64::from(u8::from(p.correct)),
                    t.rewards.len() as u64,
                ));
            }
            curve.points.push(p);
            curve.steps.push(t.rewards.len());
            curve.cut.push(!t.terminal);
        }
    }
    Ok(curves)
}

fn accuracy_csv(summaries: &[ConditionSummary]) -> Result<String> {
    let mut t = CsvText::new(&ACCURACY_COLUMNS);
    for c in summaries {
        for (r, cut) in c.rows.iter().zip(&c.cut) {
            t.row([
                c.setting.name(),
                c.setting.policy.name().to_string(),
                c.setting.rho.to_string(),
                c.setting.order.to_string(),
                r.trajectories.to_string(),
                r.runs.to_string(),
                r.correct.to_string(),
                r.fraction.to_string(),
                r.lo95.to_string(),
                r.hi95.to_string(),
                r.mean_correct_posterior.to_string(),
                r.correct_posterior_ci95.to_string(),
                r.mean_confidence.to_string(),
                r.mean_samples.to_string(),
                cut.to_string(),
                c.setting.count.to_string(),
            ]);
        }
    }
    Ok(t.finish()?)
}

fn choices_csv(summaries: &[ConditionSummary], library: &[Abstraction]) -> Result<String> {
    let mut t = CsvText::new(&CHOICES_COLUMNS);
    for c in summaries {
        for r in &c.rows {
            for (a, &n) in library.iter().zip(&r.chosen) {
                if n > 0 {
                    t.row([
                        c.setting.name(),
                        r.trajectories.to_string(),
                        a.name.clone(),
                        n.to_string(),
                    ]);
                }
            }
        }
    }
    Ok(t.finish()?)
}

fn runs_csv(
    settings: &[Setting],
    curves: &[(usize, RunCurve)],
    library: &[Abstraction],
) -> Result<String> {
    let mut t = CsvText::new(&SELECTION_RUNS_COLUMNS);
    for (i, c) in curves {
        for ((p, steps), cut) in c.points.iter().zip(&c.steps).zip(&c.cut) {
            let chosen = library.get(p.chosen).map_or("?", |a| a.name.as_str());
            t.row([
                settings[*i].name(),
                c.run.to_string(),
                c.seed.to_string(),
                c.target.clone(),
                p.trajectories.to_string(),
                steps.to_string(),
                u8::from(*cut).to_string(),
                chosen.to_owned(),
                u8::from(p.correct).to_string(),
                p.confidence.to_string(),
                p.correct_posterior.to_string(),
            ]);
        }
    }
    Ok(t.finish()?)
}

use super::write_text as write_file;

/// The fraction correct (and the mean posterior of the correct abstraction) at k = 1..10 for
/// every condition, and the figures written, as lines to print.
fn report(summaries: &[ConditionSummary], figures: Vec<PathBuf>) -> Vec<String> {
    let mut out = Vec::new();
    let k = summaries
        .iter()
        .map(|c| c.rows.len())
        .max()
        .unwrap_or(0)
        .min(10);
    let mut head = format!("{:<26}", "fraction correct, k =");
    for i in 1..=k {
        let _ = write!(head, "{i:>6}");
    }
    out.push(head);
    for c in summaries {
        let mut line = format!("{:<26}", c.setting.name());
        for r in c.rows.iter().take(k) {
            let _ = write!(line, "{:>6.2}", r.fraction);
        }
        let cut: usize = c.cut.iter().sum();
        let _ = write!(line, "   (cut trajectories: {cut})");
        out.push(line);
    }
    out.push(format!(
        "{:<26}",
        "mean posterior of the correct abstraction"
    ));
    for c in summaries {
        let mut line = format!("{:<26}", c.setting.name());
        for r in c.rows.iter().take(k) {
            let _ = write!(line, "{:>6.2}", r.mean_correct_posterior);
        }
        out.push(line);
    }
    for p in figures {
        out.push(format!("wrote {}", p.display()));
    }
    out
}
