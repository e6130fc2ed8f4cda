//! Opening a Zenoh session: the zero-configuration default on one machine, explicit endpoints,
//! or a JSON5 Zenoh configuration file for several hosts.

use std::path::PathBuf;
use std::sync::Arc;
use std::time::{Duration, Instant};

use zenoh::Wait;

use crate::BusError;
use crate::endpoints::BadMessages;
use crate::keys::{Keys, Name};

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
    /// The well-known rendezvous endpoint of the zero-configuration default (7447 on loopback;
    /// tests use a private one).
    pub well_known: String,
    /// Zenoh mode: `peer`, `client` (through a router) or `router`; `None`: the file's, or
    /// peer.
    pub mode: Option<String>,
}

impl Default for BusConfig {
    fn default() -> Self {
        BusConfig {
            namespace: Keys::default().namespace().clone(),
            connect: Vec::new(),
            listen: Vec::new(),
            config_file: None,
            well_known: WELL_KNOWN_ENDPOINT.to_owned(),
            mode: None,
        }
    }
}

impl BusConfig {
    /// The `skillbus` command-line flags that describe this configuration, for child processes
    /// (`--namespace`, then `--well-known` unless the default, `--connect`, `--listen`,
    /// `--zenoh-config`).
    pub fn to_flags(&self) -> Vec<String> {
        let mut flags = vec!["--namespace".to_owned(), self.namespace.to_string()];
        if self.well_known != WELL_KNOWN_ENDPOINT {
            flags.extend(["--well-known".to_owned(), self.well_known.clone()]);
        }
        for c in &self.connect {
            flags.extend(["--connect".to_owned(), c.clone()]);
        }
        for l in &self.listen {
            flags.extend(["--listen".to_owned(), l.clone()]);
        }
        if let Some(m) = &self.mode {
            flags.extend(["--mode".to_owned(), m.clone()]);
        }
        if let Some(f) = &self.config_file {
            flags.extend(["--zenoh-config".to_owned(), f.display().to_string()]);
        }
        flags
    }

    /// Whether this is the zero-configuration default (no file, no endpoints).
    fn is_default(&self) -> bool {
        self.config_file.is_none()
            && self.connect.is_empty()
            && self.listen.is_empty()
            && self.mode.is_none()
    }

    /// The Zenoh configuration this describes, for a process in `role` (which matters only for
    /// the zero-configuration default).
    ///
    /// Without a file and without endpoints this is the zero-configuration default: peer mode,
    /// multicast scouting off, an ephemeral loopback listener, and the well-known loopback port:
    /// the first process ([`Rendezvous::Holder`]) listens on it, every other one
    /// ([`Rendezvous::Joiner`]) connects to it, retrying. The joiners learn each other's
    /// ephemeral endpoints by gossip, so they stay meshed when the holder goes away, and the next
    /// process to start takes the port over; the joiners' retries reach it.
    pub fn zenoh_config(&self, role: Rendezvous) -> Result<zenoh::Config, BusError> {
        let mut config = match &self.config_file {
            Some(path) => zenoh::Config::from_file(path)
                .map_err(|e| BusError::Config(format!("{}: {e}", path.display())))?,
            None => {
                let mut c = zenoh::Config::default();
                set(&mut c, "mode", "\"peer\"")?;
                c
            }
        };
        if let Some(mode) = &self.mode {
            set(&mut config, "mode", &format!("{mode:?}"))?;
        }
        set(&mut config, "scouting/multicast/enabled", "false")?;
        let ephemeral = "tcp/127.0.0.1:0".to_owned();
        let (listen, connect) = match (self.is_default(), role) {
            (true, Rendezvous::Holder) => (vec![self.well_known.clone(), ephemeral], vec![]),
            (true, Rendezvous::Joiner) => (vec![ephemeral], vec![self.well_known.clone()]),
            (false, _) => (self.listen.clone(), self.connect.clone()),
        };
        if !listen.is_empty() {
            set(&mut config, "listen/endpoints", &json_list(&listen))?;
            set(&mut config, "listen/exit_on_failure", "false")?;
        }
        if !connect.is_empty() {
            set(&mut config, "connect/endpoints", &json_list(&connect))?;
            set(&mut config, "connect/exit_on_failure", "false")?;
            // Keep retrying: a joiner reaches whoever holds the well-known port next.
            set(&mut config, "connect/retry", RETRY)?;
        }
        Ok(config)
    }
}

/// A process's part in the zero-configuration rendezvous on the well-known port.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Rendezvous {
    /// Listens on the well-known port.
    Holder,
    /// Connects to the well-known port.
    Joiner,
}

/// Whether the well-known endpoint (`tcp/host:port`) can be bound right now.
fn well_known_is_free(endpoint: &str) -> bool {
    endpoint
        .strip_prefix("tcp/")
        .and_then(|addr| std::net::TcpListener::bind(addr).ok())
        .is_some()
}

/// Reconnect quickly: 200 ms at first, backing off to 2 s.
const RETRY: &str = "{ period_init_ms: 200, period_max_ms: 2000, period_increase_factor: 2 }";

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
        let open = |role| -> Result<zenoh::Session, BusError> {
            let zc = config.zenoh_config(role)?;
            zenoh::open(zc)
                .wait()
                .map_err(|e| BusError::Open(e.to_string()))
        };
        let session = if config.is_default() && well_known_is_free(&config.well_known) {
            let session = open(Rendezvous::Holder)?;
            let holds = session
                .info()
                .locators()
                .wait()
                .iter()
                .any(|l| l.to_string() == config.well_known);
            if holds {
                session
            } else {
                // Another process took the port between the probe and the bind: join it instead.
                session
                    .close()
                    .wait()
                    .map_err(|e| BusError::Open(e.to_string()))?;
                open(Rendezvous::Joiner)?
            }
        } else {
            open(Rendezvous::Joiner)?
        };
        Ok(Bus {
            session,
            keys: Keys::new(config.namespace.clone()),
            bad: Arc::default(),
        })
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
        self.session
            .info()
            .locators()
            .wait()
            .iter()
            .map(|l| l.to_string())
            .collect()
    }

    /// Number of Zenoh peers this session is connected to.
    pub fn peer_count(&self) -> usize {
        self.session.info().peers_zid().wait().count()
    }

    /// Waits (up to `max`) until this freshly opened session has found its peers: the peer count
    /// is non-zero and has not changed for a while. For short-lived clients (such as `ps`) that
    /// ask the whole bus right after joining.
    pub fn settle(&self, max: Duration) {
        let deadline = Instant::now() + max;
        let (mut last, mut stable) = (usize::MAX, 0);
        while Instant::now() < deadline {
            let n = self.peer_count();
            if n == last && n > 0 {
                stable += 1;
                if stable >= 4 {
                    return;
                }
            } else {
                stable = 0;
                last = n;
            }
            std::thread::sleep(Duration::from_millis(30));
        }
    }

    /// Messages received by this session's subscribers and queryables that could not be decoded.
    pub fn bad_messages(&self) -> u64 {
        self.bad.total()
    }

    /// Closes the session (undeclaring everything declared through it).
    pub fn close(&self) -> Result<(), BusError> {
        self.session
            .close()
            .wait()
            .map_err(|e| BusError::Open(format!("close: {e}")))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn config_file(text: &str) -> (tempfile::TempDir, PathBuf) {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("zenoh.json5");
        std::fs::write(&path, text).unwrap();
        (dir, path)
    }

    #[test]
    fn a_bad_zenoh_config_file_names_the_file_and_the_problem() {
        let (_dir, path) =
            config_file("{ mode: \"peer\",\n  listen: { endpoints: [\"tcp/127.0.0.1:0\"] \n");
        let cfg = BusConfig {
            config_file: Some(path.clone()),
            ..BusConfig::default()
        };
        let err = cfg
            .zenoh_config(Rendezvous::Joiner)
            .unwrap_err()
            .to_string();
        assert!(err.contains(&path.display().to_string()), "{err}");
        let (_dir, path) = config_file("{ mode: \"peer\", no_such_section: { a: 1 } }");
        let cfg = BusConfig {
            config_file: Some(path),
            ..BusConfig::default()
        };
        let err = cfg
            .zenoh_config(Rendezvous::Joiner)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("no_such_section") || err.contains("unknown"),
            "{err}"
        );
    }

    #[test]
    fn a_zenoh_config_file_configures_the_session() {
        let (_dir, path) =
            config_file(r#"{ mode: "peer", listen: { endpoints: ["tcp/127.0.0.1:0"] } }"#);
        let cfg = BusConfig {
            config_file: Some(path),
            ..BusConfig::default()
        };
        let bus = Bus::open(&cfg).unwrap();
        let locators = bus.locators();
        assert_eq!(locators.len(), 1, "{locators:?}");
        assert!(locators[0].starts_with("tcp/127.0.0.1:") && !locators[0].ends_with(":7447"));
        bus.close().unwrap();
    }

    #[test]
    fn the_default_is_the_rendezvous_and_explicit_endpoints_replace_it() {
        let d = BusConfig::default();
        let holder = d.zenoh_config(Rendezvous::Holder).unwrap();
        let joiner = d.zenoh_config(Rendezvous::Joiner).unwrap();
        let get = |c: &zenoh::Config, k: &str| c.get_json(k).unwrap();
        assert!(get(&holder, "listen/endpoints").contains("7447"));
        assert!(!get(&holder, "connect/endpoints").contains("7447"));
        assert!(get(&joiner, "connect/endpoints").contains("7447"));
        assert!(!get(&joiner, "listen/endpoints").contains("7447"));
        assert_eq!(get(&joiner, "scouting/multicast/enabled"), "false");
        let explicit = BusConfig {
            connect: vec!["tcp/10.0.0.2:7447".into()],
            ..BusConfig::default()
        };
        let c = explicit.zenoh_config(Rendezvous::Holder).unwrap();
        assert!(get(&c, "connect/endpoints").contains("10.0.0.2"));
        let listen = get(&c, "listen/endpoints");
        assert!(!listen.contains("127.0.0.1:7447"), "{listen}");
    }
}
