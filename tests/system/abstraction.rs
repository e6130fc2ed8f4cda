//! Abstraction selection as processes: `skillbus sim playroom` serves the spec with its
//! 17-abstraction library, `skillbus serve abstraction` ranks it, and a client streams optimal
//! sample trajectories of one option target (as a learner's `SelectionSession` would): the
//! service picks that target's pair abstraction. The command-line client does the same from
//! trajectory files, and the service stops cleanly on SIGTERM. A Playroom learner process using
//! the service (`agent playroom --selection remote`) gives each option the abstraction the
//! service chose for it.

use std::time::Duration;

use rand::SeedableRng;
use skillbus_abstraction::SelectionSession;
use skillbus_bus::msg::{LibrarySource, SelectionParams, SelectionSetup, Trajectory};
use skillbus_services::abstraction::{ClientError, RemoteSession};
use skillbus_sim::playroom::{OptionTarget, SamplePolicy, option_trajectory};

use crate::support::{Hub, WAIT, eventually};

fn target(name: &str) -> OptionTarget {
    OptionTarget::all()
        .into_iter()
        .find(|t| t.name() == name)
        .unwrap()
}

fn optimal(name: &str, n: usize, seed: u64) -> Vec<Trajectory> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|i| {
            let mut t = option_trajectory(&mut rng, target(name), SamplePolicy::Optimal, 500);
            t.id = format!("{name}-{i}");
            t
        })
        .collect()
}

#[test]
fn the_service_picks_the_pair_abstraction_of_the_sampled_target() {
    let hub = Hub::new("abstraction");
    let mut sim = hub.spawn("sim", &["sim", "playroom", "--name", "playroom"]);
    sim.wait_for_line("serving the Continuous Playroom", WAIT);
    let mut svc = hub.spawn(
        "service",
        &[
            "serve",
            "abstraction",
            "--name",
            "sel",
            "--spec-timeout",
            "15",
        ],
    );
    svc.wait_for_line("abstraction selection serving as sel", WAIT);

    let setup = SelectionSetup {
        library: LibrarySource::Env("playroom".into()),
        state_dim: None,
        num_actions: None,
        params: SelectionParams::default(),
    };
    let data = optimal("hand-ball", 8, 11);
    let mut session = RemoteSession::new(&hub.bus, setup, WAIT);
    // The first chunk opens the session once the service is reachable from here.
    let first = eventually("the service to answer", WAIT, || {
        match session.add_reply(&data[0]) {
            Ok(r) => Some(r),
            Err(ClientError::NoService { .. }) => None,
            Err(e) => panic!("{e}"),
        }
    });
    assert_eq!((first.service.as_str(), first.trajectories), ("sel", 1));
    assert_eq!(first.scores.len(), 17);
    let mut last = None;
    for t in &data[1..] {
        last = Some(session.add(t).unwrap());
    }
    let selection = last.unwrap();
    assert_eq!(selection.name(), "hand-ball");
    assert_eq!(selection.ranking.trajectories, 8);
    assert!(selection.confidence > 0.95, "{}", selection.confidence);
    assert_eq!(selection.initial.abstraction, "hand-ball");
    assert_eq!(selection.initial.weights.len(), 9);
    let closed = session.finish().unwrap();
    assert!(!closed.open);

    // Presence: the service announces itself as role `abstraction`.
    eventually("the service's presence", WAIT, || {
        let ps = hub.bus.processes(Duration::from_secs(2)).ok()?;
        ps.iter()
            .any(|p| p.role == "abstraction" && p.instance == "sel")
            .then_some(())
    });

    // The command-line client, from a file the sampler wrote, one-shot and streamed.
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("marker-bell.json");
    let file = file.to_str().unwrap();
    let out = cli(
        &hub,
        &[
            "abstraction",
            "sample",
            "--target",
            "marker-bell",
            "--count",
            "8",
            "--out",
            file,
        ],
    );
    assert!(out.iter().any(|l| l.contains("wrote 8 optimal")), "{out:?}");
    for extra in [&[][..], &["--stream"][..]] {
        let mut args = vec![
            "abstraction",
            "select",
            "--env",
            "playroom",
            "--trajectories",
            file,
        ];
        args.extend_from_slice(extra);
        let out = cli(&hub, &args);
        assert!(
            out.iter()
                .any(|l| l.starts_with("chosen: marker-bell") && l.contains("from 8 trajectories")),
            "{out:?}"
        );
        assert!(
            out.iter()
                .any(|l| l.contains("marker-bell") && l.contains("1*")),
            "the choice is ranked first: {out:?}"
        );
    }

    svc.term();
    svc.wait_for_line("abstraction selection shutting down", WAIT);
    assert!(svc.wait_exit(WAIT).success());
    sim.term();
    assert!(sim.wait_exit(WAIT).success());
}

/// Runs `skillbus <hub flags> args…` to completion and returns its output lines.
fn cli(hub: &Hub, args: &[&str]) -> Vec<String> {
    let mut p = hub.spawn(args[1], args);
    let status = p.wait_exit(Duration::from_secs(60));
    assert!(
        status.success(),
        "skillbus {args:?} failed:\n{}",
        p.seen.join("\n")
    );
    p.seen.clone()
}

/// The session id the learner opened for each option, from its log.
fn sessions_of(lines: &[String]) -> Vec<(String, String)> {
    lines
        .iter()
        .filter_map(|l| {
            let rest = l.split("option ").nth(1)?;
            let (option, id) = rest.split_once(": selection session ")?;
            Some((option.to_owned(), id.trim().to_owned()))
        })
        .collect()
}

/// A switch printed by `agent playroom`: (option, to, confidence, trajectories).
fn switches_of(lines: &[String]) -> Vec<(String, String, String, String)> {
    lines
        .iter()
        .filter_map(|l| {
            let rest = l.trim().strip_prefix("option ")?;
            let (option, rest) = rest.split_once(": ")?;
            let (_, rest) = rest.split_once(" → ")?;
            let (to, rest) = rest.split_once(" (confidence ")?;
            let (confidence, rest) = rest.split_once(", ")?;
            let trajectories = rest.strip_suffix(" trajectories)")?;
            Some((
                option.to_owned(),
                to.to_owned(),
                confidence.to_owned(),
                trajectories.to_owned(),
            ))
        })
        .collect()
}

#[test]
fn a_playroom_learner_takes_the_abstraction_the_service_chose() {
    let hub = Hub::new("abstraction-learner");
    let mut sim = hub.spawn("sim", &["sim", "playroom", "--name", "pr"]);
    sim.wait_for_line("serving the Continuous Playroom", WAIT);
    let mut svc = hub.spawn(
        "service",
        &[
            "serve",
            "abstraction",
            "--name",
            "sel",
            "--spec-timeout",
            "15",
        ],
    );
    svc.wait_for_line("abstraction selection serving as sel", WAIT);
    // Short episodes and a low commitment threshold, so that options commit within a few
    // debug-build episodes (the seed's rule is 5 trajectories at 95 %).
    let mut learner = hub.spawn(
        "learner",
        &[
            "agent",
            "playroom",
            "--env",
            "pr",
            "--options",
            "select",
            "--selection",
            "remote",
            "--episodes",
            "10",
            "--max-steps",
            "3000",
            "--option-max-steps",
            "300",
            "--select-after",
            "1",
            "--select-min-trajectories",
            "3",
            "--commit-confidence",
            "0.3",
            "--switch-confidence",
            "0.99",
            "--agent",
            "learner",
        ],
    );
    assert!(
        learner.wait_exit(Duration::from_secs(300)).success(),
        "{}",
        learner.seen.join("\n")
    );
    let sessions = sessions_of(&learner.seen);
    let switches = switches_of(&learner.seen);
    assert!(!sessions.is_empty(), "{}", learner.seen.join("\n"));
    assert!(!switches.is_empty(), "{}", learner.seen.join("\n"));
    // Every switch is to what the service chose for that option's session, at that number of
    // trajectories and with that confidence; the service's log lines come in the same order.
    for (option, to, confidence, trajectories) in &switches {
        let id = &sessions
            .iter()
            .find(|(o, _)| o == option)
            .unwrap_or_else(|| panic!("no session for option {option}"))
            .1;
        svc.wait_for_line(
            &format!(
                "session {id}: {trajectories} trajectories, chose {to} (confidence {confidence})"
            ),
            WAIT,
        );
    }
    svc.term();
    assert!(svc.wait_exit(WAIT).success());
    sim.term();
    assert!(sim.wait_exit(WAIT).success());
}
