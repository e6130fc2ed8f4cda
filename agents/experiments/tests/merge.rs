//! Shards merged: an experiment run in shards (`--shard I/N`) and merged gives, byte for byte,
//! the files of the same experiment run whole; a shard given twice or missing is an error.
#![allow(clippy::unwrap_used)]

use std::path::{Path, PathBuf};

use skillbus_experiments::studies::pinball_flat::PinballFlat;
use skillbus_experiments::{
    Condition, EpisodeRecord, ExperimentResult, HarnessConfig, MergeError, Progress, RunContext,
    Shard, merge, run_experiment, write_results,
};
use skillbus_learn::FlatConfig;
use skillbus_sim::pinball::{PinballConfig, Rules};

fn harness(runs: usize, episodes: usize, shard: Option<Shard>) -> HarnessConfig {
    HarnessConfig::new(runs, episodes)
        .base_seed(11)
        .shard(shard)
        .progress(Progress::Hidden)
}

/// Two conditions, not in name order, with awkward returns and option ids.
fn synthetic(cfg: &HarnessConfig) -> ExperimentResult {
    let learner = |scale: f64| {
        move |ctx: RunContext, emit: &mut dyn FnMut(EpisodeRecord)| {
            for e in 0..ctx.episodes {
                let ret = scale * (ctx.seed % 1000) as f64 / 7.0 - e as f64 * 0.1;
                let options = vec![(format!("skill;{}:%", ctx.run), e as u32)];
                emit(EpisodeRecord::new(ret, ctx.seed % 97 + e as u64).with_options(options));
            }
            Ok::<(), std::io::Error>(())
        }
    };
    let conditions = [
        Condition::from_fn("zeta", learner(1.0)),
        Condition::from_fn("alpha", learner(-3.5)),
    ];
    run_experiment(&conditions, cfg).unwrap()
}

fn write(result: &ExperimentResult, dir: &Path) -> Vec<PathBuf> {
    write_results(result, dir).unwrap()
}

fn assert_same_files(whole: &[PathBuf], merged_dir: &Path) {
    for file in whole {
        let name = file.file_name().unwrap();
        let merged = std::fs::read(merged_dir.join(name)).unwrap();
        assert!(
            std::fs::read(file).unwrap() == merged,
            "{} differs between the whole run and the merged shards",
            name.to_string_lossy()
        );
    }
}

#[test]
fn merged_shards_are_byte_identical_to_one_run() {
    let tmp = tempfile::tempdir().unwrap();
    let whole = write(
        &synthetic(&harness(7, 4, None)),
        &tmp.path().join("whole/results"),
    );
    let mut shards = Vec::new();
    for index in 0..3 {
        let dir = tmp.path().join(format!("shard-{index}"));
        let shard = Shard { index, count: 3 };
        let result = synthetic(&harness(7, 4, Some(shard)));
        assert!(result.conditions[0].runs.iter().all(|r| r.run % 3 == index));
        write(&result, &dir);
        shards.push(dir);
    }
    // Merged in any order of the folders.
    shards.reverse();
    let merged = merge(&shards).unwrap();
    assert_eq!(
        merged.result.conditions[0].name, "zeta",
        "the study's order is kept"
    );
    // The figures are titled with their folder's name: the merged folder has the same name.
    let out = tmp.path().join("merged/results");
    write(&merged.result, &out);
    assert_same_files(&whole, &out);

    // The negative controls: a shard twice, a shard missing, and the check itself.
    let twice = [shards[0].clone(), shards[0].clone(), shards[1].clone()];
    assert!(matches!(
        merge(&twice),
        Err(MergeError::DuplicateRun { .. })
    ));
    let missing = merge(&shards[..2]).unwrap_err();
    assert!(
        matches!(&missing, MergeError::MissingRuns { missing, .. } if !missing.is_empty()),
        "{missing}"
    );
    // One shard's files are not the whole run's: the comparison can fail.
    let partial = tmp.path().join("partial/results");
    write(
        &synthetic(&harness(7, 4, Some(Shard { index: 0, count: 3 }))),
        &partial,
    );
    let differs = std::panic::catch_unwind(|| assert_same_files(&whole, &partial));
    assert!(differs.is_err(), "the byte comparison can fail");
}

#[test]
fn a_sharded_pinball_study_merges_into_the_whole_study() {
    let study = |shard| PinballFlat {
        table: PinballConfig::resolve("simple").unwrap(),
        rules: Rules::Java,
        learner: FlatConfig {
            max_steps: 150,
            ..FlatConfig::pinball()
        },
        harness: harness(4, 3, shard),
    };
    let tmp = tempfile::tempdir().unwrap();
    let whole = write(
        &study(None).run().unwrap(),
        &tmp.path().join("whole/results"),
    );
    let dirs: Vec<PathBuf> = (0..2)
        .map(|index| {
            let dir = tmp.path().join(format!("s{index}"));
            write(&study(Some(Shard { index, count: 2 })).run().unwrap(), &dir);
            dir
        })
        .collect();
    // The figures are titled with their folder's name: the merged folder has the same name.
    let out = tmp.path().join("merged/results");
    write(&merge(&dirs).unwrap().result, &out);
    assert_same_files(&whole, &out);
}
