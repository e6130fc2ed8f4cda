//! A private bus: a session on a namespace of its own that listens only on an ephemeral
//! loopback port, and the flags that connect a child process to it (the benchmarks' peers and
//! store processes).

use crate::BusError;
use crate::keys::Name;
use crate::session::{Bus, BusConfig};

/// A session no other process joins unless given [`PrivateBus::child_flags`].
#[derive(Debug)]
pub struct PrivateBus {
    pub bus: Bus,
    pub namespace: String,
    /// The loopback endpoint the session listens on.
    pub locator: String,
    /// A Zenoh configuration file this session and its children use (transport settings).
    pub config_file: Option<std::path::PathBuf>,
}

impl PrivateBus {
    /// Opens a session on `namespace` listening on `tcp/127.0.0.1:0` (no rendezvous port).
    pub fn open(namespace: &str) -> Result<PrivateBus, BusError> {
        PrivateBus::open_with(namespace, None)
    }

    /// [`PrivateBus::open`] with a Zenoh configuration file (e.g. its transport settings) for
    /// this session and, through [`PrivateBus::child_flags`], its children.
    pub fn open_with(
        namespace: &str,
        config_file: Option<std::path::PathBuf>,
    ) -> Result<PrivateBus, BusError> {
        let bus = Bus::open(&BusConfig {
            namespace: Name::new("namespace", namespace)?,
            listen: vec!["tcp/127.0.0.1:0".to_owned()],
            config_file: config_file.clone(),
            ..BusConfig::default()
        })?;
        let locator = bus
            .locators()
            .into_iter()
            .next()
            .ok_or_else(|| BusError::Open("the session has no locator".into()))?;
        Ok(PrivateBus {
            bus,
            namespace: namespace.to_owned(),
            locator,
            config_file,
        })
    }

    /// The `skillbus` flags that join a child to this bus: the namespace, a connection to the
    /// locator, an ephemeral loopback listener of its own, and the configuration file if any.
    pub fn child_flags(&self) -> Vec<String> {
        let mut flags = PrivateBus::flags_joining(&self.namespace, &self.locator).to_vec();
        if let Some(file) = &self.config_file {
            flags.extend(["--zenoh-config".to_owned(), file.display().to_string()]);
        }
        flags
    }

    /// The flags that join a child to the bus of `namespace` listening on `locator`.
    pub fn flags_joining(namespace: &str, locator: &str) -> [String; 6] {
        [
            "--namespace".to_owned(),
            namespace.to_owned(),
            "--connect".to_owned(),
            locator.to_owned(),
            "--listen".to_owned(),
            "tcp/127.0.0.1:0".to_owned(),
        ]
    }
}
