//! `report::render_dir`: finds harness summaries one level deep and renders each to PNG + SVG.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use skillbus_experiments::report::{self, ReportError};
use skillbus_experiments::{
    Condition, EpisodeRecord, HarnessConfig, Progress, RunContext, run_experiment,
};

fn learner(ctx: RunContext, emit: &mut dyn FnMut(EpisodeRecord)) -> Result<(), std::io::Error> {
    for e in 0..ctx.episodes {
        emit(EpisodeRecord::new(
            -100.0 / (e as f64 + 1.0) - (ctx.seed % 7) as f64,
            1,
        ));
    }
    Ok(())
}

#[test]
fn renders_every_summary_one_level_deep() {
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path();
    let conds = [
        Condition::from_fn("flat", learner),
        Condition::from_fn("given", learner),
    ];
    let cfg = HarnessConfig::new(3, 20).progress(Progress::Hidden);
    let result = run_experiment(&conds, &cfg).unwrap();
    result.write_csv(root).unwrap();
    result.write_csv(root.join("exp-b")).unwrap();
    result.write_csv(root.join("a/too/deep")).unwrap();
    std::fs::write(root.join("notes.csv"), "a,b\n1,2\n").unwrap();
    std::fs::create_dir(root.join("broken")).unwrap();
    std::fs::write(
        root.join("broken/summary.csv"),
        "condition,episode,n,mean,sd,ci95\nflat,0,1,oops,0,0\n",
    )
    .unwrap();

    let found = report::find_summaries(root).unwrap();
    assert_eq!(
        found,
        vec![
            root.join("broken/summary.csv"),
            root.join("exp-b/summary.csv"),
            root.join("summary.csv"),
        ]
    );

    let items = report::render_dir(root).unwrap();
    assert_eq!(items.len(), 3);
    let err = items[0].result.as_ref().unwrap_err();
    assert!(matches!(err, ReportError::Read(_)));
    assert!(err.to_string().contains("line 2"), "{err}");
    assert_eq!(
        items[1].result.as_ref().unwrap(),
        &vec![
            root.join("exp-b/learning-curves.png"),
            root.join("exp-b/learning-curves.svg")
        ]
    );
    assert_eq!(
        items[2].result.as_ref().unwrap(),
        &vec![
            root.join("learning-curves.png"),
            root.join("learning-curves.svg")
        ]
    );
    for p in items
        .iter()
        .filter_map(|i| i.result.as_ref().ok())
        .flatten()
    {
        assert!(
            std::fs::metadata(p).unwrap().len() > 1_000,
            "{}",
            p.display()
        );
    }
    let svg = std::fs::read_to_string(root.join("exp-b/learning-curves.svg")).unwrap();
    assert!(svg.contains("exp-b"), "titled by its folder");
}

#[test]
fn other_names_and_missing_folders() {
    let p = std::path::Path::new("/r/flat_summary.csv");
    assert_eq!(
        report::curves_stem(p),
        std::path::Path::new("/r/flat_summary-learning-curves")
    );
    let err = report::render_dir(std::path::Path::new("/no/such/folder")).unwrap_err();
    assert!(err.to_string().contains("/no/such/folder"));
}
