//! The selection service over a loopback bus: inline and env-spec libraries, a streamed session
//! equal to one whole request and to the in-process selector (to the bit), every kind of bad
//! request answered with its reason, garbage counted, sessions expiring and bounded.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::time::Duration;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use skillbus_abstraction::wire::{as_sent, config_of, selection_of};
use skillbus_abstraction::{LocalSession, SelectionSession, Selector};
use skillbus_bus::endpoints::encoding_of;
use skillbus_bus::env::serve_env;
use skillbus_bus::msg::{
    Abstraction, LibrarySource, SelectionParams, SelectionReply, SelectionRequest, SelectionSetup,
    StateFeature, Trajectory,
};
use skillbus_bus::{Bus, Name};
use skillbus_services::abstraction::{
    ClientError, RemoteSession, SelectionService, ServiceConfig, request, select, select_once,
    until_served,
};
use skillbus_sim::playroom::{
    OptionTarget, Playroom, PlayroomOptions, SamplePolicy, abstraction_library, option_trajectory,
};

const WAIT: Duration = Duration::from_secs(20);

/// A server and a client session on a namespace of their own.
fn pair(test: &str) -> (Bus, Bus) {
    skillbus_test_support::loopback_pair(&format!("select-{test}"))
}

fn target(name: &str) -> OptionTarget {
    OptionTarget::all()
        .into_iter()
        .find(|t| t.name() == name)
        .unwrap()
}

fn samples(name: &str, n: usize, seed: u64) -> Vec<Trajectory> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|i| {
            let mut t = option_trajectory(&mut rng, target(name), SamplePolicy::Optimal, 500);
            t.id = format!("{name}-{i}");
            t
        })
        .collect()
}

fn inline_setup() -> SelectionSetup {
    SelectionSetup {
        library: LibrarySource::Inline(abstraction_library()),
        state_dim: Some(skillbus_sim::playroom::STATE_DIM as u32),
        num_actions: Some(skillbus_sim::playroom::NUM_ACTIONS as u32),
        params: SelectionParams::default(),
    }
}

fn local(setup: &SelectionSetup) -> Selector {
    Selector::new(
        &abstraction_library(),
        skillbus_sim::playroom::STATE_DIM,
        skillbus_sim::playroom::NUM_ACTIONS,
        config_of(&setup.params),
    )
    .unwrap()
}

/// Retries `f` while no service answers yet (the queryable is declared asynchronously).
fn when_served<T>(f: impl FnMut() -> Result<T, ClientError>) -> Result<T, ClientError> {
    until_served(WAIT, f)
}

/// A one-shot request's refusal text.
fn refusal(client: &Bus, req: &SelectionRequest) -> String {
    match when_served(|| request(client, req, WAIT)) {
        Err(ClientError::Refused { message, .. }) => message,
        other => panic!("expected a refusal, got {other:?}"),
    }
}

/// The reply without the fields that name who answered and under which session.
fn scores(r: &SelectionReply) -> SelectionReply {
    SelectionReply {
        service: String::new(),
        session: None,
        open: false,
        ..r.clone()
    }
}

#[test]
fn an_inline_library_ranks_as_the_in_process_selector_does() {
    let (server, client) = pair("inline");
    let svc = SelectionService::start(&server, ServiceConfig::new("inline-svc")).unwrap();
    let setup = inline_setup();
    let data = samples("hand-ball", 6, 1);
    let reply = when_served(|| select_once(&client, setup.clone(), data.clone(), WAIT)).unwrap();
    assert_eq!(reply.service, "inline-svc");
    assert!(!reply.open && reply.session.is_none());
    assert_eq!(reply.scores.len(), 17);
    assert_eq!(reply.chosen_score().unwrap().name, "hand-ball");
    assert_eq!(reply.trajectories, 6);
    let mut sel = local(&setup);
    for t in &data {
        sel.observe_trajectory(t).unwrap();
    }
    let want = sel.select().unwrap();
    assert_eq!(reply.samples, want.ranking.samples);
    assert_eq!(selection_of(&reply).unwrap(), as_sent(&want));
    // The initial weights are V over the 2nd-order selection basis of the pair (2 inputs).
    assert_eq!(reply.initial.weights.len(), 9);
    assert_eq!(reply.initial.fourier.order, 2);
    let st = svc.stats();
    assert_eq!((st.answered, st.refused, st.undecodable), (1, 0, 0));
}

#[test]
fn an_env_library_is_fetched_from_the_served_spec() {
    let (server, client) = pair("env");
    let _env = serve_env(
        &server,
        &Name::new("env", "room").unwrap(),
        Playroom::new(PlayroomOptions::default()),
    )
    .unwrap();
    let _svc = SelectionService::start(&server, ServiceConfig::new("env-svc")).unwrap();
    let data = samples("marker-bell", 8, 2);
    let setup = SelectionSetup {
        library: LibrarySource::Env("room".into()),
        state_dim: None,
        num_actions: None,
        params: SelectionParams::default(),
    };
    let from_env = when_served(|| select_once(&client, setup.clone(), data.clone(), WAIT)).unwrap();
    assert_eq!(from_env.chosen_score().unwrap().name, "marker-bell");
    let inline = select_once(&client, inline_setup(), data, WAIT).unwrap();
    assert_eq!(scores(&from_env), scores(&inline));
}

#[test]
fn a_streamed_session_equals_one_whole_request_and_the_local_session_to_the_bit() {
    let (server, client) = pair("stream");
    let svc = SelectionService::start(&server, ServiceConfig::new("stream-svc")).unwrap();
    let setup = inline_setup();
    let data = samples("eye-light_switch", 6, 3);
    let whole = when_served(|| select_once(&client, setup.clone(), data.clone(), WAIT)).unwrap();

    let mut remote = RemoteSession::new(&client, setup.clone(), WAIT);
    let mut here = LocalSession::new(local(&setup));
    for t in &data {
        let got = remote.add(t).unwrap();
        let want = here.add(t).unwrap();
        assert_eq!(got, as_sent(&want));
    }
    assert_eq!(remote.service(), Some("stream-svc"));
    let last = remote.finish().unwrap();
    assert!(!last.open);
    assert_eq!(scores(&last), scores(&whole));
    assert_eq!(last.chosen_score().unwrap().name, "eye-light_switch");

    // Two chunks of three under a client-chosen id give the same, and finish closes.
    let chunk = |id: &str, ts: &[Trajectory], setup: Option<SelectionSetup>, finish| {
        request(
            &client,
            &SelectionRequest {
                session: Some(id.into()),
                setup,
                trajectories: ts.to_vec(),
                finish,
            },
            WAIT,
        )
    };
    let first = chunk("chunks", &data[..3], Some(setup.clone()), false).unwrap();
    assert!(first.open && first.trajectories == 3);
    let second = chunk("chunks", &data[3..], None, true).unwrap();
    assert!(!second.open);
    assert_eq!(scores(&second), scores(&whole));
    let gone = chunk("chunks", &data[..1], None, false).unwrap_err();
    assert!(
        gone.refusal()
            .unwrap()
            .starts_with("unknown session \"chunks\""),
        "{gone}"
    );
    let st = svc.stats();
    assert_eq!((st.sessions_opened, st.sessions_open), (2, 0));
}

#[test]
fn select_streamed_reports_each_trajectory_and_ends_as_one_request() {
    let (server, client) = pair("select");
    let _svc = SelectionService::start(&server, ServiceConfig::new("select-svc")).unwrap();
    let data = samples("hand-ball", 4, 5);
    let whole = select(&client, inline_setup(), &data, WAIT, false, |_| {}).unwrap();
    let mut seen = Vec::new();
    let streamed = select(&client, inline_setup(), &data, WAIT, true, |r| {
        seen.push(r.trajectories)
    })
    .unwrap();
    assert_eq!(seen, [1, 2, 3, 4]);
    assert_eq!(scores(&streamed), scores(&whole));
}

#[test]
fn bad_requests_are_refused_with_what_is_wrong() {
    let (server, client) = pair("bad");
    let svc = SelectionService::start(&server, ServiceConfig::new("bad-svc")).unwrap();
    let good = samples("hand-ball", 2, 4);
    let once = |setup: SelectionSetup, trajectories: Vec<Trajectory>| SelectionRequest {
        session: None,
        setup: Some(setup),
        trajectories,
        finish: false,
    };
    let with_library = |lib: Vec<Abstraction>| SelectionSetup {
        library: LibrarySource::Inline(lib),
        ..inline_setup()
    };
    let mut cases: Vec<(SelectionRequest, &str)> = Vec::new();
    cases.push((
        once(with_library(Vec::new()), good.clone()),
        "the abstraction library is empty",
    ));
    let mut prior = inline_setup();
    prior.params.prior = vec![("hand-ball".into(), 2.0), ("hand-nothing".into(), 1.0)];
    cases.push((
        once(prior, good.clone()),
        "unknown abstraction \"hand-nothing\"",
    ));
    let mut short = good[0].clone();
    short.id = "short".into();
    for s in &mut short.states {
        s.truncate(3);
    }
    cases.push((
        once(inline_setup(), vec![short]),
        "state at step 0 of trajectory \"short\" has 3 entries, expected 20",
    ));
    let mut far = abstraction_library();
    far[3].features[0] = StateFeature::Diff(25, 0);
    cases.push((
        once(with_library(far), good.clone()),
        "abstraction \"eye-bell\" is invalid",
    ));
    let mut nan_state = good[1].clone();
    nan_state.id = "nan-state".into();
    nan_state.states[1][4] = f64::NAN;
    cases.push((
        once(inline_setup(), vec![good[0].clone(), nan_state]),
        "malformed trajectory \"nan-state\": state 1 has a non-finite value",
    ));
    let mut nan_reward = good[1].clone();
    nan_reward.id = "nan-reward".into();
    nan_reward.rewards[2] = f64::NAN;
    cases.push((
        once(inline_setup(), vec![nan_reward]),
        "reward at step 2 of trajectory \"nan-reward\" is not finite",
    ));
    let mut rho = inline_setup();
    rho.params.rho = 1.5;
    cases.push((once(rho, good.clone()), "invalid parameter rho = 1.5"));
    let no_env = SelectionSetup {
        library: LibrarySource::Env("nowhere".into()),
        ..inline_setup()
    };
    cases.push((
        once(no_env, good.clone()),
        "cannot get the spec of env nowhere",
    ));
    cases.push((
        once(inline_setup(), Vec::new()),
        "the request has no trajectory",
    ));
    cases.push((
        SelectionRequest {
            session: None,
            setup: None,
            trajectories: good.clone(),
            finish: false,
        },
        "needs a setup",
    ));
    cases.push((
        SelectionRequest {
            session: Some("never-opened".into()),
            setup: None,
            trajectories: good.clone(),
            finish: false,
        },
        "unknown session \"never-opened\"",
    ));
    for (req, reason) in &cases {
        let msg = refusal(&client, req);
        assert!(msg.contains(reason), "expected {reason:?} in {msg:?}");
    }
    // A session keeps its setup, and a bad chunk adds nothing of itself.
    let open = |setup: SelectionSetup, ts: Vec<Trajectory>| SelectionRequest {
        session: Some("s1".into()),
        setup: Some(setup),
        trajectories: ts,
        finish: false,
    };
    let first = request(&client, &open(inline_setup(), good[..1].to_vec()), WAIT).unwrap();
    assert_eq!(first.trajectories, 1);
    let mut other = inline_setup();
    other.params.rho = 0.9;
    let msg = refusal(&client, &open(other, good[1..].to_vec()));
    assert!(msg.contains("is open with another setup"), "{msg}");
    let mut bad = good[1].clone();
    bad.rewards[0] = f64::INFINITY;
    let msg = refusal(&client, &open(inline_setup(), vec![good[1].clone(), bad]));
    assert!(msg.contains("is not finite"), "{msg}");
    let next = request(&client, &open(inline_setup(), good[1..].to_vec()), WAIT).unwrap();
    assert_eq!(next.trajectories, 2, "the refused chunk added nothing");
    let st = svc.stats();
    assert_eq!(st.refused, cases.len() as u64 + 2);
    assert_eq!(st.answered, 2);
}

#[test]
fn garbage_is_counted_and_answered_and_the_service_keeps_going() {
    let (server, client) = pair("garbage");
    let svc = SelectionService::start(&server, ServiceConfig::new("g-svc")).unwrap();
    let key = client.keys().abstraction_select();
    // Wait until the service is reachable.
    when_served(|| select_once(&client, inline_setup(), samples("hand-ball", 1, 5), WAIT)).unwrap();
    let e = client
        .query_raw::<SelectionReply>(
            &key,
            vec![0xff, 0x00, 0x13],
            encoding_of::<SelectionRequest>(),
            WAIT,
        )
        .unwrap_err();
    assert!(e.to_string().contains("invalid request"), "{e}");
    let e = client
        .query::<String, SelectionReply>(&key, &"select something".to_owned(), WAIT)
        .unwrap_err();
    assert!(e.to_string().contains("invalid request"), "{e}");
    let e = client.get::<SelectionReply>(&key, WAIT).unwrap_err();
    assert!(
        e.to_string().contains("takes a SelectionRequest body"),
        "{e}"
    );
    let r = select_once(&client, inline_setup(), samples("hand-ball", 2, 6), WAIT).unwrap();
    assert_eq!(r.trajectories, 2);
    let st = svc.stats();
    assert_eq!(st.undecodable, 2);
    assert!(server.bad_messages() >= 2);
}

#[test]
fn idle_sessions_expire_and_open_sessions_are_bounded() {
    let (server, client) = pair("expiry");
    let mut config = ServiceConfig::new("x-svc");
    config.idle_timeout = Duration::from_secs(2);
    config.max_sessions = 1;
    let svc = SelectionService::start(&server, config).unwrap();
    let data = samples("eye-ball", 2, 7);
    let mut a = RemoteSession::new(&client, inline_setup(), WAIT);
    when_served(|| a.add_reply(&data[0])).unwrap();
    let mut b = RemoteSession::new(&client, inline_setup(), WAIT);
    let full = b.add_reply(&data[0]).unwrap_err();
    assert!(
        full.refusal()
            .unwrap()
            .contains("too many open selection sessions (1)"),
        "{full}"
    );
    // Let the idle timeout pass (the point of the test, not a synchronisation).
    std::thread::sleep(Duration::from_millis(2500));
    let gone = a.add_reply(&data[1]).unwrap_err();
    assert!(
        gone.refusal().unwrap().contains("idle for longer than 2s"),
        "{gone}"
    );
    // The expired session made room.
    assert_eq!(b.add_reply(&data[1]).unwrap().trajectories, 1);
    let st = svc.stats();
    assert_eq!((st.sessions_expired, st.sessions_open), (1, 1));
}
