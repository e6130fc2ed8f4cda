//! `cst segment` in process: the fixture's demonstrations written as CBOR and as CSV read back
//! alike, segmented into a tree whose skills are written out, and the printed lines.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use skillbus_cst::EnvShape;
use skillbus_experiments::files::{
    read_abstractions, read_segment_params, read_trajectory_file, write_json, write_skills,
};
use skillbus_experiments::segment::{Segmentation, reply_lines};
use skillbus_experiments::trajectory_csv;
use skillbus_fixtures::cst;
use skillbus_wire::msg::SkillTree;

#[test]
fn files_in_a_tree_out() {
    let dir = tempfile::tempdir().unwrap();
    let demos = cst::demos(&cst::skills(11), 20, "fixture");
    let cbor = dir.path().join("d.cbor");
    std::fs::write(&cbor, skillbus_wire::codec::encode(&demos[0]).unwrap()).unwrap();
    let vars: Vec<String> = (0..=cst::VARS).map(|i| format!("s{i}")).collect();
    let vars: Vec<&str> = vars.iter().map(String::as_str).collect();
    let csv = dir.path().join("demo.csv");
    std::fs::write(&csv, trajectory_csv::write(&demos, &vars)).unwrap();
    let (library, params) = (
        dir.path().join("library.json"),
        dir.path().join("params.json"),
    );
    write_json(&library, &cst::library()).unwrap();
    write_json(&params, &cst::params()).unwrap();

    let from_cbor = read_trajectory_file(&cbor).unwrap();
    let from_csv = read_trajectory_file(&csv).unwrap();
    assert_eq!(from_csv.len(), 2);
    assert_eq!(from_cbor[0].states, from_csv[0].states);
    assert_eq!(from_csv[1].id, "demo-e1");

    let segmentation = Segmentation {
        env: "fixture".into(),
        abstractions: read_abstractions(&library).unwrap(),
        shape: EnvShape::infer(&from_csv).unwrap(),
        params: read_segment_params(Some(&params)).unwrap(),
        prefix: "t".into(),
        created_ms: 7,
    };
    let reply = segmentation.run(&from_csv).unwrap();
    assert_eq!(reply.segments.len(), 2);
    assert!(!reply.tree.skills.is_empty());
    assert!(reply.tree.skills.iter().all(|s| s.id.starts_with("t-n")));
    assert!(reply.tree.skills.iter().all(|s| s.created_ms == 7));
    let lines = reply_lines(&reply);
    assert!(
        lines[0].starts_with("trajectory demo-e0: [0.."),
        "{lines:?}"
    );
    assert_eq!(lines.len(), 2 + reply.tree.skills.len());

    let out = dir.path().join("skills");
    assert_eq!(
        write_skills(&out, &reply.tree).unwrap(),
        reply.tree.skills.len()
    );
    let tree: SkillTree =
        serde_json::from_str(&std::fs::read_to_string(out.join("tree.json")).unwrap()).unwrap();
    assert_eq!(tree, reply.tree);
    let first = &reply.tree.skills[0].id;
    assert!(out.join(format!("{first}.cbor")).exists());
}

#[test]
fn a_trajectory_that_is_neither_cbor_nor_text_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.bin");
    std::fs::write(&bad, [0xff, 0xfe, 0x00]).unwrap();
    let e = read_trajectory_file(&bad).unwrap_err().to_string();
    assert!(e.contains("bad.bin") && e.contains("not UTF-8"), "{e}");
}
