//! The Playroom experiment: overall learning curves of the Playroom agents (seed
//! Fig. 4.9), steps per episode, for agents given optimal option policies, agents given the
//! correct abstraction, agents with no abstraction and agents using abstraction selection
//! (in process), with Welch tests between them and every selection commitment/switch in
//! `switches.csv`.
//!
//! The seed's figure has a dashed line at episode 5, the first episode in which selection may
//! commit; the learning-curve figure has no marker, so `--select-after` (default 5) is stated
//! in the title instead.

use std::sync::Mutex;
use std::time::Instant;

use std::path::{Path, PathBuf};

use skillbus_playroom::{
    OptionKind, PlayroomAgent, PlayroomConfig, PlayroomError, Switch, local_sessions,
};
use skillbus_sim::playroom::{Playroom, PlayroomOptions};
use skillbus_wire::Env;

use super::Result;
use super::steps::{write_step_tests, write_steps};
use crate::format::SWITCHES_COLUMNS;
use crate::{
    Condition, CsvText, EpisodeRecord, ExperimentError, HarnessConfig, RunContext, run_experiment,
    summary_lines, write_results,
};

/// The Playroom experiment: agents of the given option kinds on the Continuous Playroom.
#[derive(Debug, Clone)]
pub struct PlayroomStudy {
    pub playroom: PlayroomConfig,
    /// The first episode selection may commit in (for the figure's title).
    pub select_after: u64,
    pub kinds: Vec<OptionKind>,
    pub harness: HarnessConfig,
}

/// Runs the conditions, writes the CSVs, figures, `step-tests.csv` and `switches.csv` into
/// `dir`; returns the files and the lines to print.
///
/// # Errors
/// No conditions, a failed run, a file that cannot be written.
pub fn playroom(a: &PlayroomStudy, dir: &Path) -> Result<(Vec<PathBuf>, Vec<String>)> {
    if a.kinds.is_empty() {
        return Err(ExperimentError::Invalid("no conditions to run".into()));
    }
    let cfg = a.playroom;
    let switches: Mutex<Vec<(usize, Switch)>> = Mutex::new(Vec::new());
    let switches_ref = &switches;
    let conditions: Vec<Condition<'_>> = a
        .kinds
        .iter()
        .map(|&kind| {
            Condition::from_fn(
                kind.name(),
                move |ctx: RunContext, emit: &mut dyn FnMut(EpisodeRecord)| {
                    let mut env = Playroom::new(PlayroomOptions {
                        seed: ctx.seed,
                        max_steps: None,
                    });
                    let sessions = (kind == OptionKind::Selection).then(|| {
                        local_sessions(env.spec().abstractions.clone(), cfg.selection.selector)
                    });
                    let mut agent = PlayroomAgent::new(env.spec(), kind, cfg, ctx.seed, sessions)?;
                    for _ in 0..ctx.episodes {
                        let report = agent.episode(&mut env, None)?;
                        if !report.changes.switches.is_empty()
                            && let Ok(mut all) = switches_ref.lock()
                        {
                            all.extend(report.changes.switches.into_iter().map(|s| (ctx.run, s)));
                        }
                        emit(report.record);
                    }
                    Ok::<(), PlayroomError>(())
                },
            )
        })
        .collect();
    let started = Instant::now();
    let result = run_experiment(&conditions, &a.harness)?;
    drop(conditions);
    let elapsed = started.elapsed().as_secs_f64();
    let mut files = write_results(&result, dir)?;
    let mut lines = summary_lines(&result, a.harness.episodes, elapsed);
    let title = format!(
        "playroom (selection allowed from episode {})",
        a.select_after
    );
    files.extend(write_steps(&result, dir, &title)?);
    let e = a.harness.episodes;
    let windows = [0..5.min(e), 5.min(e)..10.min(e), e.saturating_sub(10)..e];
    let pairs = [
        ("selection", "none"),
        ("given", "none"),
        ("given", "selection"),
        ("selection", "given"),
        ("optimal", "given"),
    ];
    let (tests, test_lines) = write_step_tests(&result, &pairs, &windows, dir)?;
    files.push(tests);
    lines.extend(test_lines);
    let mut all = switches.into_inner().unwrap_or_default();
    all.sort_by_key(|(run, s)| (*run, s.episode));
    files.push(write_switches(&all, dir, &mut lines)?);
    lines.push(format!("wall time {elapsed:.1} s"));
    Ok((files, lines))
}

/// Every commitment and switch, and how many ended in the correct pair abstraction.
fn write_switches(all: &[(usize, Switch)], dir: &Path, lines: &mut Vec<String>) -> Result<PathBuf> {
    let mut out = CsvText::new(&SWITCHES_COLUMNS);
    for (run, s) in all {
        out.row([
            run.to_string(),
            s.episode.to_string(),
            s.option.to_string(),
            s.from.to_string(),
            s.to.to_string(),
            (s.to == s.option).to_string(),
            s.confidence.to_string(),
            s.trajectories.to_string(),
            s.resumed.to_string(),
        ]);
    }
    let firsts: Vec<&Switch> = all
        .iter()
        .filter(|(_, s)| s.from == "differences")
        .map(|(_, s)| s)
        .collect();
    if !firsts.is_empty() {
        let correct = firsts.iter().filter(|s| s.to == s.option).count();
        let mean_episode =
            firsts.iter().map(|s| s.episode as f64).sum::<f64>() / firsts.len() as f64;
        lines.push(format!(
            "selection: {} first commitments ({correct} to the correct abstraction, mean episode {:.1}), {} later switches",
            firsts.len(),
            mean_episode + 1.0,
            all.len() - firsts.len()
        ));
    }
    let path = dir.join("switches.csv");
    super::write_text(&path, &out.finish()?)?;
    Ok(path)
}
