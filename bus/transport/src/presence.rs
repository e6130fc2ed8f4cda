//! Presence: a liveliness token per process under `alive/{role}/{instance}`, a `ProcessInfo`
//! queryable beside it, listing of live processes, and a watcher of joins and leaves.

use std::collections::BTreeMap;
use std::sync::{Arc, Mutex};
use std::time::{Duration, SystemTime, UNIX_EPOCH};

use zenoh::Wait;
use zenoh::sample::SampleKind;

use crate::BusError;
use crate::endpoints::Queryable;
use crate::keys::Name;
use crate::msg::ProcessInfo;
use crate::session::Bus;

/// A process's presence on the bus. Dropping it (or the process dying) withdraws it.
#[derive(Debug)]
pub struct Presence {
    _token: zenoh::liveliness::LivelinessToken,
    _info: Queryable<ProcessInfo, ProcessInfo>,
    info: Arc<Mutex<ProcessInfo>>,
    key: String,
    instance: String,
}

impl Presence {
    /// Says what this process serves (an environment, a service, a page), for `skillbus ps`
    /// and dashboards: each item once, in order.
    pub fn serves(&self, what: impl Into<String>) {
        let what = what.into();
        if let Ok(mut info) = self.info.lock()
            && !info.serves.contains(&what)
        {
            info.serves.push(what);
        }
    }

    /// The liveliness key of this process.
    pub fn key(&self) -> &str {
        &self.key
    }

    /// The instance name this process announced.
    pub fn instance(&self) -> &str {
        &self.instance
    }
}

/// A process seen alive, and what it says about itself (if it answered in time).
#[derive(Debug, Clone, PartialEq)]
pub struct LiveProcess {
    pub role: String,
    pub instance: String,
    pub info: Option<ProcessInfo>,
}

/// A join or a leave.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum PresenceEvent {
    Joined { role: String, instance: String },
    Left { role: String, instance: String },
}

/// A running presence watcher. Dropping it stops the watch.
#[derive(Debug)]
pub struct PresenceWatcher {
    _inner: zenoh::pubsub::Subscriber<()>,
}

/// This machine's host name (`localhost` when it cannot be read).
pub fn hostname() -> String {
    hostname::get()
        .map(|h| h.to_string_lossy().into_owned())
        .unwrap_or_else(|_| "localhost".to_owned())
}

/// Milliseconds since the Unix epoch.
pub fn now_ms() -> u64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map(|d| d.as_millis() as u64)
        .unwrap_or(0)
}

impl Bus {
    /// Declares this process alive as `role`/`instance`, answering `ProcessInfo` queries on the
    /// same key.
    pub fn announce(&self, role: &Name, instance: &Name, host: &str) -> Result<Presence, BusError> {
        let key = self.keys().alive(role, instance);
        let token = self
            .session
            .liveliness()
            .declare_token(key.clone())
            .wait()
            .map_err(|e| BusError::Declare {
                what: "liveliness token",
                key: key.clone(),
                reason: e.to_string(),
            })?;
        let info = ProcessInfo {
            role: role.to_string(),
            instance: instance.to_string(),
            host: host.to_owned(),
            pid: std::process::id(),
            started_ms: now_ms(),
            version: env!("CARGO_PKG_VERSION").to_owned(),
            serves: Vec::new(),
        };
        let info = Arc::new(Mutex::new(info));
        let answer = info.clone();
        let queryable = self.serve(
            key.clone(),
            move |_req: crate::endpoints::Request<ProcessInfo>| {
                answer
                    .lock()
                    .map(|i| i.clone())
                    .map_err(|_| "process info poisoned".to_owned())
            },
        )?;
        Ok(Presence {
            _token: token,
            _info: queryable,
            info,
            key,
            instance: instance.to_string(),
        })
    }

    /// Declares this process alive as `role` under `instance` (default: `HOST-PID`), with the
    /// characters a key chunk cannot hold replaced by `_`, and logs the join.
    pub fn announce_as(&self, role: &str, instance: Option<&str>) -> Result<Presence, BusError> {
        self.announce_on(role, instance, None)
    }

    /// [`Bus::announce_as`] under host label `host` instead of the machine's host name (the
    /// manifest's host label of `skillbus up --host`, or hosts that share one name).
    pub fn announce_on(
        &self,
        role: &str,
        instance: Option<&str>,
        host: Option<&str>,
    ) -> Result<Presence, BusError> {
        let host = host.map_or_else(hostname, str::to_owned);
        let instance = match instance {
            Some(i) => i.to_owned(),
            None => format!("{host}-{}", std::process::id()),
        };
        let role = Name::new("role", role)?;
        let instance = Name::new(
            "instance",
            instance.replace(['/', '*', '$', '?', '#', ' '], "_"),
        )?;
        let presence = self.announce(&role, &instance, &host)?;
        tracing::info!(zid = %self.zid(), locators = ?self.locators(), "joined the bus as {role}/{instance}");
        Ok(presence)
    }

    /// Lists the live processes of this namespace, with their self-descriptions.
    pub fn processes(&self, timeout: Duration) -> Result<Vec<LiveProcess>, BusError> {
        let key = self.keys().all_alive();
        let replies = self
            .session
            .liveliness()
            .get(key.clone())
            .timeout(timeout)
            .wait()
            .map_err(|e| BusError::Declare {
                what: "liveliness query",
                key: key.clone(),
                reason: e.to_string(),
            })?;
        let mut live: BTreeMap<String, LiveProcess> = BTreeMap::new();
        while let Ok(reply) = replies.recv() {
            if let Ok(sample) = reply.result() {
                let k = sample.key_expr().as_str();
                if let Some((role, instance)) = self.keys().parse_alive(k) {
                    live.insert(
                        k.to_owned(),
                        LiveProcess {
                            role: role.to_owned(),
                            instance: instance.to_owned(),
                            info: None,
                        },
                    );
                }
            }
        }
        if !live.is_empty() {
            for reply in self.get_all::<ProcessInfo>(&key, timeout)? {
                if let (Some(p), Ok(info)) = (live.get_mut(&reply.key), reply.result) {
                    p.info = Some(info);
                }
            }
        }
        Ok(live.into_values().collect())
    }

    /// Watches joins and leaves in this namespace; `history` also reports those already alive.
    pub fn watch_presence<F>(&self, history: bool, on_event: F) -> Result<PresenceWatcher, BusError>
    where
        F: Fn(PresenceEvent) + Send + Sync + 'static,
    {
        let key = self.keys().all_alive();
        let keys = self.keys().clone();
        let inner = self
            .session
            .liveliness()
            .declare_subscriber(key.clone())
            .history(history)
            .callback(move |sample| {
                if let Some((role, instance)) = keys.parse_alive(sample.key_expr().as_str()) {
                    let (role, instance) = (role.to_owned(), instance.to_owned());
                    on_event(match sample.kind() {
                        SampleKind::Put => PresenceEvent::Joined { role, instance },
                        SampleKind::Delete => PresenceEvent::Left { role, instance },
                    });
                }
            })
            .wait()
            .map_err(|e| BusError::Declare {
                what: "liveliness subscriber",
                key,
                reason: e.to_string(),
            })?;
        Ok(PresenceWatcher { _inner: inner })
    }
}
