//! The CST service over a loopback bus: a `cst/segment` query answered with the same tree as
//! the in-process pipeline, bad requests answered with their reason, garbage counted, and the
//! streaming mode publishing the merged tree's skills on `skills/{id}`.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::collections::HashMap;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use skillbus_bus::endpoints::Update;
use skillbus_bus::msg::{
    ModelLibrary, SegmentParams, SegmentReply, SegmentRequest, SkillDef, Trajectory,
};
use skillbus_bus::{Bus, Name};
use skillbus_services::cst::{CstService, ServiceConfig, StreamConfig, Streamer, segment};
use skillbus_test_support::fixtures::cst;

const WAIT: Duration = Duration::from_secs(60);

fn pair(test: &str) -> (Bus, Bus) {
    skillbus_test_support::loopback_pair(&format!("cst-{test}"))
}

fn params() -> SegmentParams {
    cst::params()
}

fn demos(env: &str) -> Vec<Trajectory> {
    cst::demos(&cst::skills(42), 0, env)
}

fn request(trajectories: Vec<Trajectory>) -> SegmentRequest {
    SegmentRequest {
        env: "synthetic".into(),
        library: ModelLibrary::Inline(cst::library()),
        trajectories,
        params: params(),
        id_prefix: Some("q".into()),
    }
}

/// Waits until the service is routed to `client` (an empty request gets its refusal).
fn ready(client: &Bus) {
    let start = Instant::now();
    while let Err(skillbus_bus::BusError::NoResponder { .. }) =
        segment(client, &request(vec![]), WAIT)
    {
        assert!(start.elapsed() < WAIT, "the service never answered");
        std::thread::sleep(Duration::from_millis(50));
    }
}

fn remote_error(r: Result<SegmentReply, skillbus_bus::BusError>) -> String {
    match r {
        Ok(reply) => panic!("expected a refusal, got {} skills", reply.tree.skills.len()),
        Err(e) => e.to_string(),
    }
}

#[test]
fn a_segment_query_returns_the_merged_tree() {
    let (server, client) = pair("query");
    let service = CstService::start(&server, ServiceConfig::new("cst-test")).unwrap();
    ready(&client);
    let reply = segment(&client, &request(demos("synthetic")), WAIT).unwrap();
    assert_eq!(reply.service, "cst-test");
    assert_eq!(reply.segments.len(), 2);
    for s in &reply.segments {
        let models: Vec<&str> = s.segments.iter().map(|x| x.model.as_str()).collect();
        assert_eq!(models, ["x0", "x2", "x1"], "{}", s.trajectory);
        let skills: Vec<&str> = s.segments.iter().map(|x| x.skill.as_str()).collect();
        assert_eq!(skills, ["q-n2", "q-n1", "q-n0"]);
    }
    let parents: Vec<(&str, Option<&str>)> = reply
        .tree
        .skills
        .iter()
        .map(|d| (d.id.as_str(), d.parent.as_deref()))
        .collect();
    assert_eq!(
        parents,
        [
            ("q-n0", None),
            ("q-n1", Some("q-n0")),
            ("q-n2", Some("q-n1"))
        ]
    );
    assert!(
        reply
            .tree
            .skills
            .iter()
            .all(|d| d.provenance.agent == "cst-test")
    );
    assert_eq!(service.stats().answered, 1);
    service.shutdown();
}

#[test]
fn bad_requests_are_answered_with_their_reason() {
    let (server, client) = pair("bad");
    let service = CstService::start(&server, ServiceConfig::new("cst-bad")).unwrap();
    ready(&client);
    let before = service.stats().refused;
    let e = remote_error(segment(&client, &request(vec![]), WAIT));
    assert!(e.contains("at least one trajectory"), "{e}");
    let mut r = request(demos("synthetic"));
    r.params.kept_particles = 500;
    let e = remote_error(segment(&client, &r, WAIT));
    assert!(e.contains("kept_particles"), "{e}");
    let mut r = request(demos("synthetic"));
    r.trajectories[1].rewards.pop();
    let e = remote_error(segment(&client, &r, WAIT));
    assert!(e.contains("trajectory d1"), "{e}");
    let mut r = request(demos("synthetic"));
    r.library = ModelLibrary::Env("nowhere".into());
    let e = remote_error(segment(&client, &r, WAIT));
    assert!(e.contains("names env nowhere"), "{e}");
    r.env = "nowhere".into();
    let e = remote_error(segment(&client, &r, WAIT));
    assert!(e.contains("sim/nowhere/spec"), "{e}");
    // A body of another type is counted and answered, and the service keeps going.
    let key = client.keys().cst_segment();
    let wrong: Result<SegmentReply, _> = client.query(&key, &demos("synthetic")[0], WAIT);
    assert!(wrong.is_err());
    let none: Result<SegmentReply, _> = client.get(&key, WAIT);
    assert!(remote_error(none).contains("takes a SegmentRequest body"));
    assert_eq!(service.stats().undecodable, 1);
    assert!(segment(&client, &request(demos("synthetic")), WAIT).is_ok());
    let st = service.stats();
    assert_eq!((st.answered, st.refused - before), (1, 5));
    service.shutdown();
}

#[test]
fn streaming_publishes_the_merged_trees_skills() {
    let (server, client) = pair("stream");
    let streamer = Streamer::start(
        &server,
        StreamConfig {
            name: "cs".into(),
            library: Some(cst::library()),
            params: params(),
            spec_timeout: Duration::from_secs(1),
        },
    )
    .unwrap();
    let seen: Arc<Mutex<HashMap<String, SkillDef>>> = Arc::default();
    let s = seen.clone();
    let _sub = client
        .subscribe::<SkillDef, _>(client.keys().all_skills(), move |u| {
            if let Update::Put { value, .. } = u {
                s.lock().unwrap().insert(value.id.clone(), value);
            }
        })
        .unwrap();
    std::thread::sleep(Duration::from_millis(500));
    let source = Name::new("source", "test").unwrap();
    let trajectories = demos("synthetic");
    let start = Instant::now();
    let mut last_put: Option<Instant> = None;
    loop {
        // Repeated until heard (the streamer ignores a trajectory id it already merged).
        if last_put.is_none_or(|t| t.elapsed() > Duration::from_secs(2)) {
            for t in &trajectories {
                let key = client
                    .keys()
                    .trajectory(&source, &Name::new("id", t.id.as_str()).unwrap());
                client.put(&key, t).unwrap();
            }
            last_put = Some(Instant::now());
            client
                .put_raw(
                    &client
                        .keys()
                        .trajectory(&source, &Name::new("id", "junk").unwrap()),
                    vec![1, 2, 3],
                    skillbus_bus::endpoints::encoding_of::<Trajectory>(),
                )
                .unwrap();
        }
        let done = {
            let seen = seen.lock().unwrap();
            seen.len() == 3 && seen.values().all(|d| d.version == 2)
        };
        if done {
            break;
        }
        assert!(
            start.elapsed() < WAIT,
            "skills seen: {:?}",
            seen.lock().unwrap().keys()
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    let seen = seen.lock().unwrap();
    assert_eq!(seen["cs-synthetic-n0"].parent, None);
    assert_eq!(
        seen["cs-synthetic-n1"].parent.as_deref(),
        Some("cs-synthetic-n0")
    );
    assert_eq!(
        seen["cs-synthetic-n2"].parent.as_deref(),
        Some("cs-synthetic-n1")
    );
    assert_eq!(
        seen["cs-synthetic-n2"].provenance.trajectories,
        ["d0", "d1"]
    );
    let st = streamer.stats();
    assert_eq!((st.merged, st.refused), (2, 0));
    assert!(st.undecodable >= 1, "{st:?}");
    assert_eq!(st.published, 3 + 3);
}
