//! Two sessions on one namespace over loopback TCP, the second connected to the first, neither
//! on the well-known rendezvous: a server and its client in one process.

use skillbus_bus::{Bus, BusConfig, Name};

/// A server and a client session on a namespace of their own (`{test}-{pid}-{n}`).
pub fn loopback_pair(test: &str) -> (Bus, Bus) {
    let namespace = Name::new("namespace", crate::unique_namespace(test)).unwrap();
    let server = Bus::open(&BusConfig {
        namespace: namespace.clone(),
        listen: vec!["tcp/127.0.0.1:0".into()],
        ..BusConfig::default()
    })
    .unwrap();
    let client = Bus::open(&BusConfig {
        namespace,
        connect: server.locators(),
        listen: vec!["tcp/127.0.0.1:0".into()],
        ..BusConfig::default()
    })
    .unwrap();
    (server, client)
}
