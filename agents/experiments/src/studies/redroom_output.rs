//! What `experiment redroom` writes, and the lines it prints: `task1-episodes.csv`,
//! `task1-summary.csv` and `task1.png`/`.svg` (Fig. 6.4), `sequences.csv`, `skills.csv`
//! (Table 6.1), `segments.png`/`.svg` (Fig. 6.5: run 0's first demonstration coloured by
//! skill), `task2.csv` and `task2.png`/`.svg` (Fig. 6.6), `task2-test.csv`; the columns are
//! documented in [`crate::format`] (`REDROOM_*_COLUMNS`).

use std::path::{Path, PathBuf};

use skillbus_dashboards::figures::{
    BoxPlot, Corner, Curve, CurvePoint, LearningCurves, TrajectoryFigure, save_png_and_svg,
};
use skillbus_stats::summarize;

use super::redroom::RedRoomResult;
use super::{Result, write_text};
use crate::format::{
    REDROOM_EPISODES_COLUMNS, REDROOM_SEQUENCES_COLUMNS, REDROOM_SKILLS_COLUMNS,
    REDROOM_SUMMARY_COLUMNS, REDROOM_TASK2_COLUMNS, REDROOM_TASK2_TEST_COLUMNS,
};
use crate::{Context, CsvText};

/// Whether the ranges of `a` and `b` overlap.
fn overlap(a: &[f64], b: &[f64]) -> bool {
    let range = |v: &[f64]| {
        v.iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &x| {
                (lo.min(x), hi.max(x))
            })
    };
    let ((a0, a1), (b0, b1)) = (range(a), range(b));
    a0 <= b1 && b0 <= a1
}

/// Writes every file into `dir`; returns the files and the lines to print.
///
/// # Errors
/// A file or figure cannot be written.
pub fn write(
    result: &RedRoomResult,
    geometry: skillbus_wire::msg::Geometry,
    dir: &Path,
) -> Result<(Vec<PathBuf>, Vec<String>)> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let mut files = Vec::new();
    let mut put = |name: &str, text: String| -> Result<()> {
        let path = dir.join(name);
        write_text(&path, &text)?;
        files.push(path);
        Ok(())
    };
    let runs = &result.runs;
    let episodes = runs.first().map_or(0, |r| r.task1_minutes.len());

    let mut t = CsvText::new(&REDROOM_EPISODES_COLUMNS);
    for (r, run) in runs.iter().enumerate() {
        for (e, m) in run.task1_minutes.iter().enumerate() {
            t.row([r.to_string(), e.to_string(), m.to_string()]);
        }
    }
    put("task1-episodes.csv", t.finish()?)?;
    let per_episode: Vec<_> = (0..episodes)
        .map(|e| summarize(&runs.iter().map(|r| r.task1_minutes[e]).collect::<Vec<_>>()))
        .collect();
    let mut t = CsvText::new(&REDROOM_SUMMARY_COLUMNS);
    for (e, s) in per_episode.iter().enumerate() {
        t.row([
            e.to_string(),
            s.n.to_string(),
            s.mean.to_string(),
            s.sd.to_string(),
            s.ci95.to_string(),
        ]);
    }
    put("task1-summary.csv", t.finish()?)?;
    let mut t = CsvText::new(&REDROOM_SEQUENCES_COLUMNS);
    for (r, run) in runs.iter().enumerate() {
        t.row([
            r.to_string(),
            run.final_sequence.len().to_string(),
            run.final_sequence.join(" "),
        ]);
    }
    put("sequences.csv", t.finish()?)?;
    let mut t = CsvText::new(&REDROOM_SKILLS_COLUMNS);
    for (r, run) in runs.iter().enumerate() {
        for (d, rows) in run.segmentations.iter().enumerate() {
            for row in rows {
                t.row([
                    r.to_string(),
                    d.to_string(),
                    row.letter.to_string(),
                    row.abstraction.clone(),
                    row.description.clone(),
                    row.start.to_string(),
                    row.end.to_string(),
                ]);
            }
        }
    }
    put("skills.csv", t.finish()?)?;
    let innate: Vec<f64> = runs.iter().map(|r| r.task2_innate).collect();
    let skills: Vec<f64> = runs.iter().map(|r| r.task2_skills).collect();
    let mut t = CsvText::new(&REDROOM_TASK2_COLUMNS);
    for (r, run) in runs.iter().enumerate() {
        t.row([r.to_string(), "innate".into(), run.task2_innate.to_string()]);
        t.row([r.to_string(), "skills".into(), run.task2_skills.to_string()]);
    }
    put("task2.csv", t.finish()?)?;
    let (a, b) = (summarize(&innate), summarize(&skills));
    let test = &result.test;
    let overlaps = overlap(&innate, &skills);
    let mut t = CsvText::new(&REDROOM_TASK2_TEST_COLUMNS);
    t.row([
        "innate".to_owned(),
        "skills".to_owned(),
        a.n.to_string(),
        b.n.to_string(),
        a.mean.to_string(),
        b.mean.to_string(),
        a.sd.to_string(),
        b.sd.to_string(),
        (b.mean / a.mean).to_string(),
        test.t.to_string(),
        test.df.to_string(),
        test.p_two_sided.to_string(),
        overlaps.to_string(),
    ]);
    put("task2-test.csv", t.finish()?)?;

    // Figures.
    let curve = |name: &str, values: Vec<(f64, f64, f64)>| Curve {
        name: name.to_owned(),
        points: values
            .into_iter()
            .map(|(episode, mean, ci)| CurvePoint { episode, mean, ci })
            .collect(),
    };
    let mut curves = vec![curve(
        "mean (95 % CI)",
        per_episode
            .iter()
            .enumerate()
            .map(|(e, s)| ((e + 1) as f64, s.mean, s.ci95))
            .collect(),
    )];
    for (r, run) in runs.iter().enumerate().take(8) {
        curves.push(curve(
            &format!("run {r}"),
            run.task1_minutes
                .iter()
                .enumerate()
                .map(|(e, m)| ((e + 1) as f64, *m, f64::NAN))
                .collect(),
        ));
    }
    let fig = LearningCurves {
        title: Some("Red Room task 1: learning with innate controllers (Fig. 6.4)".into()),
        x_label: "episode".into(),
        y_label: "minutes (simulated)".into(),
        legend: Corner::UpperRight,
        curves,
    };
    files.extend(save_png_and_svg(&fig, dir.join("task1"), (1000, 650))?);
    if let Some(run) = runs.first() {
        let [x0, y0, x1, y1] = geometry.bounds.unwrap_or([0.0, 0.0, 1.0, 1.0]);
        let fig = TrajectoryFigure::new(geometry, run.segmented_path.clone())
            .title("A task-1 solution segmented into skills (Fig. 6.5)")
            .ranges((x0 - 0.1, x1 + 0.1), (y0 - 0.1, y1 + 0.1))
            .y_down(false)
            .legend(Corner::LowerRight);
        files.extend(save_png_and_svg(&fig, dir.join("segments"), (1000, 700))?);
    }
    let fig = BoxPlot::new(
        "minutes to first completion (simulated)",
        vec![
            ("innate controllers".into(), innate.clone()),
            ("acquired skills".into(), skills.clone()),
        ],
    )
    .title("Red Room task 2: first completion (Fig. 6.6)");
    files.extend(save_png_and_svg(&fig, dir.join("task2"), (800, 650))?);

    // Lines.
    let mut lines = Vec::new();
    if let (Some(first), Some(last)) = (per_episode.first(), per_episode.last()) {
        lines.push(format!(
            "task 1: episode 1 {:.1} min, episode {episodes} {:.1} min (mean of {} runs); demonstrations {:.1} min",
            first.mean,
            last.mean,
            runs.len(),
            summarize(&runs.iter().flat_map(|r| r.demo_minutes.clone()).collect::<Vec<_>>()).mean
        ));
    }
    let reference: Vec<&str> = runs
        .first()
        .and_then(|r| r.segmentations.first())
        .map(|rows| rows.iter().map(|x| x.abstraction.as_str()).collect())
        .unwrap_or_default();
    let (mut same, mut total) = (0, 0);
    for run in runs {
        for rows in &run.segmentations {
            total += 1;
            let seq: Vec<&str> = rows.iter().map(|x| x.abstraction.as_str()).collect();
            same += usize::from(seq == reference);
        }
    }
    lines.push(format!(
        "CST: run 0's first demonstration has {} skills ({}); {same} of {total} demonstrations segment into that same sequence",
        reference.len(),
        reference.join(", ")
    ));
    // Table 6.1 for run 0's first demonstration.
    if let Some(rows) = runs.first().and_then(|r| r.segmentations.first()) {
        lines.push("  skill  abstraction      steps      description".to_owned());
        for x in rows {
            lines.push(format!(
                "  {:<5}  {:<15}  {:>4}–{:<4}  {}",
                x.letter, x.abstraction, x.start, x.end, x.description
            ));
        }
    }
    lines.push(format!(
        "task 2, first completion: innate {:.1} ± {:.1} min, skills {:.1} ± {:.1} min; ratio {:.2}; Welch t = {:.2}, df = {:.1}, p = {:.2e} (two-sided); ranges {}",
        a.mean,
        a.sd,
        b.mean,
        b.sd,
        b.mean / a.mean,
        test.t,
        test.df,
        test.p_two_sided,
        if overlaps { "overlap" } else { "do not overlap" }
    ));
    for f in &files {
        lines.push(format!("wrote {}", f.display()));
    }
    Ok((files, lines))
}
