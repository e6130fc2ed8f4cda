//! Motor modalities (seed §5.4): a change of a trajectory's mode forces a changepoint, and a
//! modality's segments use only its abstractions.
#![allow(clippy::unwrap_used)]

use skillbus_cst::synthetic::abstractions;
use skillbus_cst::{CstSetup, EnvShape, TreeBuilder};
use skillbus_fixtures::cst::{VARS, params, skills};
use skillbus_wire::msg::{Modality, Trajectory};

fn builder(
    modalities: Vec<Modality>,
    t: &Trajectory,
) -> Result<TreeBuilder, skillbus_cst::CstError> {
    let shape = EnvShape::infer(std::slice::from_ref(t)).unwrap();
    let p = skillbus_wire::msg::SegmentParams {
        modalities,
        ..params()
    };
    CstSetup::new(&abstractions(VARS + 1, 5), &p, &shape).map(TreeBuilder::new)
}

fn demo() -> Trajectory {
    skillbus_fixtures::cst::demos(&skills(7), 70, "synthetic").remove(0)
}

#[test]
fn a_mode_switch_is_a_changepoint_and_each_modality_keeps_to_its_abstractions() {
    let mut t = demo();
    let n = t.actions.len();
    let half = n / 2;
    t.modes = (0..n)
        .map(|i| if i < half { "arm:0" } else { "wheels:1" }.to_owned())
        .collect();
    let modalities = vec![
        Modality {
            mode: "arm".into(),
            prefix: "x0".into(),
        },
        Modality {
            mode: "wheels".into(),
            prefix: "x1".into(),
        },
    ];
    let mut b = builder(modalities, &t).unwrap();
    let c = b.add(t).unwrap();
    let segs = b.chain(c).unwrap().to_vec();
    assert!(segs.iter().any(|s| s.start == half), "{segs:?}");
    for s in &segs {
        let expected = if s.start < half { 0 } else { 1 };
        assert_eq!(s.model, expected, "segment {}..{}", s.start, s.end);
        assert!(
            s.start >= half || s.end <= half,
            "a segment crosses the switch"
        );
    }
    // Pieces of one modality with different labels are split too.
    let mut t = demo();
    let third = t.actions.len() / 3;
    t.modes = (0..t.actions.len())
        .map(|i| format!("arm:{}", usize::from(i >= third)))
        .collect();
    let mut b = builder(vec![], &t).unwrap();
    let c = b.add(t).unwrap();
    assert!(b.chain(c).unwrap().iter().any(|s| s.start == third));
}

#[test]
fn a_modality_matching_no_abstraction_and_a_wrong_count_of_modes_are_refused() {
    let t = demo();
    let err = builder(
        vec![Modality {
            mode: "arm".into(),
            prefix: "endpoint-".into(),
        }],
        &t,
    )
    .err()
    .unwrap();
    assert!(
        err.to_string()
            .contains("no abstraction's name begins with `endpoint-`"),
        "{err}"
    );
    let mut bad = t.clone();
    bad.modes = vec!["arm".into(); 3];
    let mut b = builder(vec![], &t).unwrap();
    let err = b.add(bad).unwrap_err();
    assert!(err.to_string().contains("3 modes for"), "{err}");
}
