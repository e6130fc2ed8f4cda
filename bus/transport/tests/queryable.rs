//! Queryables on loopback: deferred replies from another thread, and gathering every replica.
#![allow(clippy::unwrap_used)]

use std::time::Duration;

use skillbus_test_support::loopback_pair;

#[test]
fn deferred_replies_come_from_another_thread_and_gather_sees_every_replica() {
    let (a, b) = loopback_pair("deferred");
    let key = format!("skillbus/{}/demo/answer", a.keys().namespace());
    let (tx, rx) = std::sync::mpsc::channel::<skillbus_bus::endpoints::Responder<String>>();
    let worker = std::thread::spawn(move || {
        for responder in rx {
            responder.reply(&"later".to_owned());
        }
    });
    let _qa = a
        .serve_deferred::<String, String, _>(key.clone(), true, move |_req, responder| {
            let _ = tx.send(responder);
        })
        .unwrap();
    let _qb = b
        .serve_deferred::<String, String, _>(key.clone(), true, |req, responder| match req.body {
            Some(body) => responder.reply(&format!("now {body}")),
            None => responder.reply_err("no body"),
        })
        .unwrap();
    // Both sessions see each other's queryables.
    let deadline = std::time::Instant::now() + Duration::from_secs(10);
    let mut got = Vec::new();
    while std::time::Instant::now() < deadline {
        got = a
            .gather::<String, String>(&key, Some(&"x".to_owned()), Duration::from_secs(5))
            .unwrap();
        if got.len() == 2 {
            break;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let mut answers: Vec<_> = got.into_iter().map(|r| r.result.unwrap()).collect();
    answers.sort();
    assert_eq!(answers, ["later", "now x"]);
    let errs = b
        .gather::<String, String>(&key, None, Duration::from_secs(5))
        .unwrap();
    assert!(
        errs.iter()
            .any(|r| matches!(&r.result, Err(m) if m == "no body")),
        "{errs:?}"
    );
    drop(_qa);
    worker.join().unwrap();
}
