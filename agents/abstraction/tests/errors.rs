//! Bad input gets a typed error that names the problem, and a refused call changes nothing:
//! unknown abstraction, dimension mismatch, NaN/inf, singular system, empty data, bad library
//! or prior.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod support;

use skillbus_abstraction::{Prior, Sample, SelectError, Selector, SelectorConfig};
use skillbus_wire::msg::{Action, FourierKind, StateFeature};
use support::{abstraction, spec, trajectory};

fn library() -> Vec<skillbus_wire::msg::Abstraction> {
    vec![
        abstraction("a", vec![StateFeature::Var(0)], spec(2, FourierKind::Full)),
        abstraction(
            "null",
            vec![StateFeature::Var(0), StateFeature::Var(1)],
            spec(1, FourierKind::Independent),
        ),
    ]
}

fn selector(eta: f64) -> Selector {
    let config = SelectorConfig {
        eta,
        ..SelectorConfig::default()
    };
    Selector::new(&library(), 2, 3, config).unwrap()
}

fn good() -> skillbus_wire::msg::Trajectory {
    trajectory(
        "good",
        vec![
            vec![0.1, 0.2],
            vec![0.5, 0.9],
            vec![0.7, 0.3],
            vec![0.9, 0.5],
        ],
        vec![-1.0, -1.0, 3.0],
    )
}

#[test]
fn unknown_abstraction() {
    let mut s = selector(1e-4);
    s.observe_trajectory(&good()).unwrap();
    let e = s.fit("nope").unwrap_err();
    assert!(
        matches!(&e, SelectError::UnknownAbstraction { name, known } if name == "nope" && known.len() == 2)
    );
    assert!(e.to_string().contains("\"nope\""));
    assert!(s.initial_value("nope").is_err() && s.statistics("nope").is_err());
}

#[test]
fn dimension_mismatch_and_non_finite_values_change_nothing() {
    let mut s = selector(1e-4);
    s.observe(&Sample::new(&[0.5, 0.5], 1.0)).unwrap();
    let before = s.open_statistics("a").unwrap().clone();
    let e = s.observe(&Sample::new(&[0.5], 1.0)).unwrap_err();
    assert!(
        matches!(
            e,
            SelectError::Dimension {
                got: 1,
                expected: 2,
                ..
            }
        ),
        "{e}"
    );
    assert!(
        e.to_string().contains("sample 1 of the open trajectory"),
        "{e}"
    );
    for bad in [
        Sample::new(&[f64::NAN, 0.5], 1.0),
        Sample::new(&[0.5, f64::INFINITY], 1.0),
        Sample::new(&[0.5, 0.5], f64::NAN),
        Sample::new(&[0.5, 0.5], f64::NEG_INFINITY),
    ] {
        assert!(
            matches!(s.observe(&bad), Err(SelectError::NonFinite { .. })),
            "{bad:?}"
        );
    }
    let act = Action::Discrete(7);
    assert!(matches!(
        s.observe(&Sample::new(&[0.5, 0.5], 1.0).with_action(&act)),
        Err(SelectError::Action(_))
    ));
    assert_eq!(s.open_statistics("a").unwrap(), &before);

    // A trajectory with one bad step is refused as a whole.
    let mut t = good();
    t.rewards[1] = f64::NAN;
    let e = s.observe_trajectory(&t).unwrap_err();
    assert!(
        e.to_string()
            .contains("reward at step 1 of trajectory \"good\""),
        "{e}"
    );
    let mut t = good();
    t.states[2] = vec![0.1, 0.2, 0.3];
    assert!(matches!(
        s.observe_trajectory(&t),
        Err(SelectError::Trajectory { .. })
    ));
    let wide = trajectory("wide", vec![vec![0.0; 3]; 2], vec![1.0]);
    assert!(matches!(
        s.observe_trajectory(&wide),
        Err(SelectError::Dimension { .. })
    ));
    assert!(matches!(
        s.observe_trajectory_weighted(&good(), &[0.9]),
        Err(SelectError::Dimension { .. })
    ));
    assert_eq!(s.open_statistics("a").unwrap(), &before);
    assert_eq!(s.trajectories(), 0);
}

#[test]
fn empty_data() {
    let mut s = selector(1e-4);
    assert!(matches!(s.rank(), Err(SelectError::EmptyData(_))));
    // An unfinished trajectory is not data for a ranking yet.
    s.observe(&Sample::new(&[0.5, 0.5], 1.0)).unwrap();
    assert!(matches!(s.select(), Err(SelectError::EmptyData(_))));
    s.end_trajectory();
    assert!(s.rank().is_ok());
    // Ending again adds no empty trajectory.
    s.end_trajectory();
    assert_eq!(s.trajectories(), 1);
}

#[test]
fn singular_systems() {
    // With η = 0 the independent basis's repeated constant columns make A singular: that
    // abstraction is reported, and scored with posterior 0; the other one still ranks.
    let mut s = selector(0.0);
    for _ in 0..3 {
        s.observe_trajectory(&good()).unwrap();
    }
    let e = s.fit("null").unwrap_err();
    assert!(
        matches!(&e, SelectError::Singular { abstraction, features: 4, samples: 9, eta } if abstraction == "null" && *eta == 0.0),
        "{e}"
    );
    let r = s.rank().unwrap();
    assert_eq!(r.get("null").unwrap().posterior, 0.0);
    assert!(r.get("null").unwrap().fit.is_err());
    assert_eq!(r.best_entry().name, "a");
    assert!((r.confidence() - 1.0).abs() < 1e-15);
    // When nothing can be scored the ranking is the error.
    let lib = vec![library()[1].clone()];
    let config = SelectorConfig {
        eta: 0.0,
        ..SelectorConfig::default()
    };
    let mut only = Selector::new(&lib, 2, 3, config).unwrap();
    only.observe_trajectory(&good()).unwrap();
    assert!(matches!(only.select(), Err(SelectError::Singular { .. })));
    // Regularisation (the seed's η) fixes it.
    let mut reg = selector(1e-4);
    reg.observe_trajectory(&good()).unwrap();
    assert!(reg.fit("null").is_ok());
}

#[test]
fn bad_libraries_priors_and_parameters() {
    let cfg = SelectorConfig::default();
    assert!(matches!(
        Selector::new(&[], 2, 3, cfg),
        Err(SelectError::EmptyLibrary)
    ));
    let mut dup = library();
    dup.push(dup[0].clone());
    assert!(matches!(
        Selector::new(&dup, 2, 3, cfg),
        Err(SelectError::DuplicateAbstraction { name }) if name == "a"
    ));
    let far = vec![abstraction(
        "far",
        vec![StateFeature::Var(5)],
        spec(2, FourierKind::Full),
    )];
    let e = Selector::new(&far, 2, 3, cfg).unwrap_err();
    assert!(matches!(&e, SelectError::InvalidAbstraction { name, .. } if name == "far"));
    assert!(e.to_string().contains("state variable 5"), "{e}");
    let huge = vec![abstraction(
        "huge",
        (0..2).map(StateFeature::Var).collect(),
        spec(100_000, FourierKind::Full),
    )];
    assert!(matches!(
        Selector::new(&huge, 2, 3, cfg),
        Err(SelectError::InvalidAbstraction { .. })
    ));
    let bad = SelectorConfig { rho: 1.2, ..cfg };
    assert!(matches!(
        Selector::new(&library(), 2, 3, bad),
        Err(SelectError::Parameter { name: "rho", .. })
    ));
    let s = Selector::new(&library(), 2, 3, cfg).unwrap();
    assert!(matches!(
        s.clone().with_prior(Prior::Weights(vec![1.0])),
        Err(SelectError::Prior(_))
    ));
    assert!(s.with_prior(Prior::Weights(vec![0.0, 2.0])).is_ok());
}
