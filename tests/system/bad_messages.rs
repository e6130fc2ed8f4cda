//! Garbage on `sim/*/transitions` is counted and logged; the subscriber keeps going.

use std::sync::mpsc;

use skillbus_bus::endpoints::{Update, encoding_of};
use skillbus_bus::msg::{SkillDef, Transition};
use skillbus_bus::{Bus, BusConfig, Name};
use zenoh::bytes::Encoding;

use crate::support::{Hub, WAIT, eventually};

#[test]
fn garbage_does_not_stop_a_subscriber() {
    let hub = Hub::new("garbage");
    let (tx, rx) = mpsc::channel();
    let sub = hub
        .bus
        .subscribe::<Transition, _>(hub.bus.keys().all_transitions(), move |u| {
            if let Update::Put { value, .. } = u {
                let _ = tx.send(value);
            }
        })
        .unwrap();

    // A second session (another "process" on the bus) publishes garbage of every kind.
    let evil = Bus::open(&BusConfig {
        namespace: Name::new("namespace", hub.ns.clone()).unwrap(),
        connect: vec![hub.locator.clone()],
        ..BusConfig::default()
    })
    .unwrap();
    let key = format!("skillbus/{}/sim/evil/transitions", hub.ns);
    let mut primes = 0;
    eventually(
        "the garbage publisher to reach the subscriber",
        WAIT,
        || {
            evil.put_raw(&key, vec![0xff, 0x00, 0x13], encoding_of::<Transition>())
                .unwrap();
            primes += 1;
            (sub.bad_messages() > 0).then_some(())
        },
    );
    let before = primes;
    evil.put_raw(
        &key,
        b"not cbor at all".to_vec(),
        encoding_of::<Transition>(),
    )
    .unwrap();
    evil.put_raw(&key, vec![1, 2, 3], Encoding::TEXT_PLAIN)
        .unwrap();
    evil.put_raw(&key, vec![0xa0], encoding_of::<SkillDef>())
        .unwrap();
    evil.put_raw(
        &key,
        vec![0xa0],
        Encoding::APPLICATION_CBOR.with_schema("skillbus.Transition/v9"),
    )
    .unwrap();

    // A real simulator publishes real transitions: they still arrive.
    let mut sim = hub.spawn("sim", &["sim", "pinball", "--name", "real"]);
    sim.wait_for_line("serving Pinball", WAIT);
    let name = Name::new("env", "real").unwrap();
    let mut env = skillbus_bus::env::RemoteEnv::connect(&hub.bus, &name, WAIT, WAIT).unwrap();
    use skillbus_bus::Env;
    env.reset(Some(0)).unwrap();
    let sent = env.step(&skillbus_bus::msg::Action::Discrete(1)).unwrap();
    let got = rx.recv_timeout(WAIT).unwrap();
    assert_eq!(got, sent);
    eventually("all garbage counted", WAIT, || {
        (sub.bad_messages() >= before + 4).then_some(())
    });
    assert_eq!(sub.bad_messages(), before + 4);
    assert!(hub.bus.bad_messages() >= before + 4);
}
