//! Queries on loopback: a timeout, no responder and a remote error are told apart.
#![allow(clippy::unwrap_used)]
use std::time::{Duration, Instant};

use skillbus_bus::BusError;
use skillbus_test_support::loopback_pair;

#[test]
fn timeout_no_responder_and_remote_errors_are_told_apart() {
    let (server, client) = loopback_pair("query-errors");
    let base = format!("skillbus/{}/test", server.keys().namespace());
    let _slow = server
        .serve(
            format!("{base}/slow"),
            |_req: skillbus_bus::endpoints::Request<String>| {
                std::thread::sleep(Duration::from_millis(800));
                Ok("late".to_owned())
            },
        )
        .unwrap();
    let _failing = server
        .serve(
            format!("{base}/failing"),
            |_req: skillbus_bus::endpoints::Request<String>| {
                Err::<String, _>("the answer is not known".to_owned())
            },
        )
        .unwrap();
    // Wait until the client sees the queryables (a remote error proves it).
    let deadline = Instant::now() + Duration::from_secs(10);
    let remote = loop {
        match client.get::<String>(&format!("{base}/failing"), Duration::from_secs(2)) {
            Err(e @ BusError::Remote { .. }) => break e,
            _ if Instant::now() > deadline => panic!("queryable never became visible"),
            _ => std::thread::sleep(Duration::from_millis(20)),
        }
    };
    assert!(
        remote.to_string().contains("the answer is not known"),
        "{remote}"
    );

    let start = Instant::now();
    let err = client
        .get::<String>(&format!("{base}/slow"), Duration::from_millis(200))
        .unwrap_err();
    assert!(matches!(err, BusError::Timeout { .. }), "{err}");
    assert!(
        start.elapsed() < Duration::from_millis(700),
        "{:?}",
        start.elapsed()
    );

    let start = Instant::now();
    let err = client
        .get::<String>(&format!("{base}/nobody"), Duration::from_secs(3))
        .unwrap_err();
    assert!(matches!(err, BusError::NoResponder { .. }), "{err}");
    assert!(
        start.elapsed() < Duration::from_secs(1),
        "{:?}",
        start.elapsed()
    );
    assert!(err.to_string().contains("test/nobody"), "{err}");

    // Waiting: nobody for the whole wait is NoResponder after it, not before.
    let waiting = |key: &str, wait: Duration| {
        client.get_waiting::<String>(&format!("{base}/{key}"), wait, Duration::from_secs(1))
    };
    let start = Instant::now();
    let err = waiting("nobody", Duration::from_millis(300)).unwrap_err();
    assert!(matches!(err, BusError::NoResponder { .. }), "{err}");
    assert!(start.elapsed() >= Duration::from_millis(300));
    assert!(
        start.elapsed() < Duration::from_secs(2),
        "{:?}",
        start.elapsed()
    );
    // A responder that appears while the client waits is answered.
    let late = format!("{base}/late");
    let appear = std::thread::spawn(move || {
        std::thread::sleep(Duration::from_millis(400));
        server
            .serve(late, |_req: skillbus_bus::endpoints::Request<String>| {
                Ok("here".to_owned())
            })
            .map(|q| (server, q))
    });
    let got = waiting("late", Duration::from_secs(10)).unwrap();
    assert_eq!(got, "here");
    assert!(start.elapsed() >= Duration::from_millis(300));
    let _kept = appear.join().unwrap().unwrap();
    // A remote error ends the wait at once.
    let start = Instant::now();
    let err = waiting("failing", Duration::from_secs(5)).unwrap_err();
    assert!(matches!(err, BusError::Remote { .. }), "{err}");
    assert!(
        start.elapsed() < Duration::from_secs(2),
        "{:?}",
        start.elapsed()
    );
}
