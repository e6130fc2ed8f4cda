//! Opening a Zenoh session: the zero-configuration default on one machine, explicit endpoints,
//! or a JSON5 Zenoh configuration file for several hosts.

use std::path::PathBuf;
use std::sync::Arc;

use zenoh::Wait;

use crate::endpoints::BadMessages;
use crate::keys::{Keys, Name};
use crate::BusError;

/// The well-known loopback endpoint every process connects to by default, and the first one holds.
pub const WELL_KNOWN_ENDPOINT: &str = "tcp/127.0.0.1:7447";

/// How to join the bus.
#[derive(Debug, Clone)]
pub struct BusConfig {
    /// Namespace that separates experiments sharing one network.
    pub namespace: Name,
    /// Endpoints to dial (`tcp/host:port`, `tls/host:port`, …). Replaces the default.
    pub connect: Vec<String>,
    /// Endpoints to listen on. Replaces the default.
    pub listen: Vec<String>,
    /// A JSON5 Zenoh configuration file (mode, endpoints, TLS, authentication, access control).
    /// `connect`/`listen`, when given, override its endpoints.
    pub config_file: Option<PathBuf>,
}

impl Default for BusConfig {
    fn default() -> Self {
        BusConfig {
            namespace: Keys::default().namespace().clone(),
            connect: Vec::new(),
            listen: Vec::new(),
            config_file: None,
        }
    }
}

impl BusConfig {
    /// The Zenoh configuration this describes.
    ///
    /// Without a file and without endpoints this is the zero-configuration default: peer mode,
    /// multicast scouting off, listen on the well-known loopback port (if free) and on an
    /// ephemeral one, connect to the well-known port (retrying). The first process holds 7447;
    /// the others learn each other's ephemeral endpoints by gossip, so they stay meshed when it
    /// goes away.
    pub fn zenoh_config(&self) -> Result<zenoh::Config, BusError> {
        let mut config = match &self.config_file {
            Some(path) => zenoh::Config::from_file(path)
                .map_err(|e| BusError::Config(format!("{}: {e}", path.display())))?,
            None => {
                let mut c = zenoh::Config::default();
                set(&mut c, "mode", "\"peer\"")?;
                c
            }
        };
        set(&mut config, "scouting/multicast/enabled", "false")?;
        let defaults = self.config_file.is_none() && self.connect.is_empty() && self.listen.is_empty();
        let (listen, connect) = if defaults {
            (
                vec![WELL_KNOWN_ENDPOINT.to_owned(), "tcp/127.0.0.1:0".to_owned()],
                vec![WELL_KNOWN_ENDPOINT.to_owned()],
            )
        } else {
            (self.listen.clone(), self.connect.clone())
        };
        if !listen.is_empty() {
            set(&mut config, "listen/endpoints", &json_list(&listen))?;
            set(&mut config, "listen/exit_on_failure", "false")?;
        }
        if !connect.is_empty() {
            set(&mut config, "connect/endpoints", &json_list(&connect))?;
            set(&mut config, "connect/exit_on_failure", "false")?;
            // Keep retrying: a newcomer finds whoever holds the well-known port next.
            set(&mut config, "connect/retry/period_init_ms", "200")?;
            set(&mut config, "connect/retry/period_max_ms", "2000")?;
        }
        Ok(config)
    }
}

fn set(config: &mut zenoh::Config, key: &str, value: &str) -> Result<(), BusError> {
    config
        .insert_json5(key, value)
        .map_err(|e| BusError::Config(format!("{key} = {value}: {e}")))
}

fn json_list(items: &[String]) -> String {
    serde_json::to_string(items).unwrap_or_else(|_| "[]".to_owned())
}

/// An open bus: a Zenoh session, the key space of one namespace, and bad-message accounting.
///
/// Cheap to clone; every clone shares the session.
#[derive(Clone)]
pub struct Bus {
    pub(crate) session: zenoh::Session,
    keys: Keys,
    pub(crate) bad: Arc<BadMessages>,
}

impl std::fmt::Debug for Bus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Bus")
            .field("zid", &self.session.zid().to_string())
            .field("namespace", self.keys.namespace())
            .finish()
    }
}

impl Bus {
    /// Opens a session as `config` describes.
    pub fn open(config: &BusConfig) -> Result<Bus, BusError> {
        let zc = config.zenoh_config()?;
        let session = zenoh::open(zc).wait().map_err(|e| BusError::Open(e.to_string()))?;
        Ok(Bus { session, keys: Keys::new(config.namespace.clone()), bad: Arc::default() })
    }

    /// The key space of this bus's namespace.
    pub fn keys(&self) -> &Keys {
        &self.keys
    }

    /// The underlying Zenoh session (for raw Zenoh work such as benchmarks).
    pub fn session(&self) -> &zenoh::Session {
        &self.session
    }

    /// This session's Zenoh id.
    pub fn zid(&self) -> String {
        self.session.zid().to_string()
    }

    /// The endpoints this session listens on (for others to `--connect` to).
    pub fn locators(&self) -> Vec<String> {
        self.session.info().locators().wait().iter().map(|l| l.to_string()).collect()
    }

    /// Number of Zenoh peers this session is connected to.
    pub fn peer_count(&self) -> usize {
        self.session.info().peers_zid().wait().count()
    }

    /// Messages received by this session's subscribers and queryables that could not be decoded.
    pub fn bad_messages(&self) -> u64 {
        self.bad.total()
    }

    /// Closes the session (undeclaring everything declared through it).
    pub fn close(&self) -> Result<(), BusError> {
        self.session.close().wait().map_err(|e| BusError::Open(format!("close: {e}")))
    }
}
