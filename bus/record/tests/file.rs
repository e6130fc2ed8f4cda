//! The recording format without the bus: channels per topic with their schemas, a summary
//! that counts every message, and a file cut inside its last chunk read up to the chunk before.
#![allow(clippy::unwrap_used)]

use skillbus_record::{Info, Recording};

#[test]
fn a_recording_counts_its_channels_and_a_cut_file_keeps_its_closed_chunks() {
    let dir = tempfile::tempdir().unwrap();
    let whole = dir.path().join("whole.mcap");
    let file = std::fs::File::create(&whole).unwrap();
    let mut rec = Recording::new(file, "whole.mcap").unwrap();
    let cbor = "application/cbor;skillbus.Transition/v1";
    for i in 0..100u64 {
        rec.write("sim/a/transitions", cbor, &[0xa0, i as u8], 1_000 + i)
            .unwrap();
    }
    rec.write_liveliness("alive/sim/a", true, 1_050).unwrap();
    rec.flush().unwrap();
    for i in 0..50u64 {
        rec.write(
            "metrics/x/episodes",
            "application/cbor;skillbus.EpisodeStat/v1",
            &[1],
            2_000 + i,
        )
        .unwrap();
    }
    let summary = rec.finish().unwrap();
    let bytes = std::fs::read(&whole).unwrap();
    let info = Info::read(&whole).unwrap();
    assert!(info.complete);
    assert_eq!(info.messages, 151);
    assert_eq!((info.start_ns, info.end_ns), (1_000, 2_049));
    let topics: Vec<(&str, u64, Option<&str>)> = info
        .channels
        .iter()
        .map(|c| (c.topic.as_str(), c.messages, c.schema.as_deref()))
        .collect();
    assert_eq!(
        topics,
        [
            ("_liveliness", 1, Some("skillbus.Liveliness")),
            ("metrics/x/episodes", 50, Some("skillbus.EpisodeStat/v1")),
            ("sim/a/transitions", 100, Some("skillbus.Transition/v1")),
        ]
    );

    // Cut in the middle of the chunk written after the flush: the first chunk survives.
    let cut = dir.path().join("cut.mcap");
    assert_eq!(summary.chunk_indexes.len(), 2);
    let last = &summary.chunk_indexes[1];
    let at = usize::try_from(last.chunk_start_offset + last.chunk_length / 2).unwrap();
    std::fs::write(&cut, &bytes[..at]).unwrap();
    let info = Info::read(&cut).unwrap();
    assert!(!info.complete);
    assert_eq!(info.messages, 101, "{info:?}");
}

#[test]
fn a_file_that_is_not_a_recording_is_named_in_the_error() {
    let dir = tempfile::tempdir().unwrap();
    let text = dir.path().join("notes.txt");
    std::fs::write(&text, "not an MCAP file at all").unwrap();
    let e = Info::read(&text).unwrap_err().to_string();
    assert!(e.starts_with(&text.display().to_string()), "{e}");
    let missing = dir.path().join("missing.mcap");
    let e = Info::read(&missing).unwrap_err().to_string();
    assert!(
        e.contains("missing.mcap") && e.contains("No such file"),
        "{e}"
    );
}
