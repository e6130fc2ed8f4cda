//! The bus into the [`DashState`]: one subscription to the namespace's messages (transitions,
//! episode statistics, skills, service answers; anything that does not decode is counted on
//! the status line), the presence of processes (each asked what it is, twice: at its join and
//! again a little later, when it has said what it serves), and each environment's spec,
//! asked on a thread of its own when the environment is first seen.

use std::collections::HashMap;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use serde::de::DeserializeOwned;
use skillbus_bus::msg::{
    EnvSpec, EpisodeStat, Message, ProcessInfo, SegmentReply, SelectionReply, SkillDef, Transition,
};
use skillbus_bus::presence::{PresenceEvent, PresenceWatcher, now_ms};
use skillbus_bus::{Bus, BusError, Name, codec};
use zenoh::Wait;

use crate::server::Shared;
use crate::state::Event;

/// How long a spec or process query waits, and how soon a failed spec is asked again.
const QUERY_TIMEOUT: Duration = Duration::from_secs(3);
const SPEC_RETRY: Duration = Duration::from_secs(10);

/// The running subscriptions; dropping it stops them.
pub struct Feed {
    _messages: zenoh::pubsub::Subscriber<()>,
    _presence: PresenceWatcher,
}

impl std::fmt::Debug for Feed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Feed").finish_non_exhaustive()
    }
}

#[derive(Clone)]
struct Ctx {
    bus: Bus,
    shared: Arc<Shared>,
    asked: Arc<Mutex<HashMap<String, Instant>>>,
}

impl Feed {
    /// Subscribes on `bus` and feeds `shared`.
    ///
    /// # Errors
    /// A subscription cannot be declared.
    pub fn start(bus: &Bus, shared: Arc<Shared>) -> Result<Feed, BusError> {
        let ctx = Ctx {
            bus: bus.clone(),
            shared,
            asked: Arc::default(),
        };
        let c = ctx.clone();
        let presence = bus.watch_presence(true, move |ev| match ev {
            PresenceEvent::Joined { role, instance } => {
                c.shared.apply(|s| Some(s.joined(&role, &instance)));
                let c = c.clone();
                let spawned = std::thread::Builder::new()
                    .name("dash-process".into())
                    .spawn(move || describe(&c, &role, &instance));
                if let Err(e) = spawned {
                    tracing::warn!("dash: cannot ask a process: {e}");
                }
            }
            PresenceEvent::Left { role, instance } => {
                c.shared.apply(|s| Some(s.left(&role, &instance)));
            }
        })?;
        let keys = bus.keys().clone();
        let all = keys.under("**");
        let c = ctx;
        let messages = bus
            .session()
            .declare_subscriber(all.clone())
            .callback(move |sample| {
                let Some(key) = keys.relative(sample.key_expr().as_str()) else {
                    return;
                };
                let encoding = sample.encoding().to_string();
                let schema = encoding.split_once(';').map(|(_, s)| s);
                let payload = sample.payload().to_bytes();
                take(&c, key, schema, &payload);
            })
            .wait()
            .map_err(|e| BusError::Declare {
                what: "dashboard subscriber",
                key: all,
                reason: e.to_string(),
            })?;
        Ok(Feed {
            _messages: messages,
            _presence: presence,
        })
    }
}

fn decode<T: Message + DeserializeOwned>(
    c: &Ctx,
    key: &str,
    schema: Option<&str>,
    payload: &[u8],
) -> Option<T> {
    match codec::decode::<T>(schema, payload) {
        Ok(v) => Some(v),
        Err(e) => {
            tracing::debug!("dash: {key}: {e}");
            c.shared.apply(|s| Some(s.bad(key)));
            None
        }
    }
}

/// One message of the namespace.
fn take(c: &Ctx, key: &str, schema: Option<&str>, payload: &[u8]) {
    let parts: Vec<&str> = key.split('/').collect();
    match parts.as_slice() {
        ["sim", env, "transitions"] => {
            if let Some(t) = decode::<Transition>(c, key, schema, payload) {
                c.shared.apply(|s| s.transition(env, &t, now_ms()));
                want_spec(c, env);
            }
        }
        ["metrics", agent, "episodes"] => {
            if let Some(st) = decode::<EpisodeStat>(c, key, schema, payload) {
                c.shared.apply(|s| s.episode(agent, &st));
            }
        }
        ["skills", _] => {
            if let Some(def) = decode::<SkillDef>(c, key, schema, payload) {
                let env = def.env.clone();
                c.shared.apply(|s| s.skill(def));
                want_spec(c, &env);
            }
        }
        ["answers", "abstraction", instance] => {
            if let Some(r) = decode::<SelectionReply>(c, key, schema, payload) {
                c.shared
                    .apply(|s| Some(s.selection(instance, &r, now_ms())));
            }
        }
        ["answers", "cst", instance] => {
            if let Some(r) = decode::<SegmentReply>(c, key, schema, payload) {
                c.shared
                    .apply(|s| Some(s.segmentation(instance, &r, now_ms())));
            }
        }
        _ => {}
    }
}

/// Asks `env`'s spec, unless it is known or was asked lately.
fn want_spec(c: &Ctx, env: &str) {
    let wanted = c.shared.read(|s| s.wants_spec(env));
    if !wanted {
        return;
    }
    {
        let Ok(mut asked) = c.asked.lock() else {
            return;
        };
        if asked.get(env).is_some_and(|at| at.elapsed() < SPEC_RETRY) {
            return;
        }
        asked.insert(env.to_owned(), Instant::now());
    }
    let (c, env) = (c.clone(), env.to_owned());
    let spawned = std::thread::Builder::new()
        .name("dash-spec".into())
        .spawn(move || {
            let got = Name::new("env", env.as_str())
                .map_err(|e| e.to_string())
                .and_then(|name| {
                    c.bus
                        .get::<EnvSpec>(&c.bus.keys().sim_spec(&name), QUERY_TIMEOUT)
                        .map_err(|e| e.to_string())
                });
            match got {
                Ok(spec) => c.shared.apply_all(|s| s.spec(&env, spec)),
                Err(e) => tracing::info!("dash: no spec of env {env} yet: {e}"),
            }
        });
    if let Err(e) = spawned {
        tracing::warn!("dash: cannot ask a spec: {e}");
    }
}

/// Asks a process what it is, at once and again when it has settled.
fn describe(c: &Ctx, role: &str, instance: &str) {
    let (Ok(r), Ok(i)) = (Name::new("role", role), Name::new("instance", instance)) else {
        return;
    };
    let key = c.bus.keys().alive(&r, &i);
    for wait in [Duration::from_millis(200), Duration::from_secs(3)] {
        std::thread::sleep(wait);
        if let Ok(info) = c.bus.get::<ProcessInfo>(&key, QUERY_TIMEOUT) {
            c.shared.apply(|s| s.process_info(info));
        }
    }
}

impl Shared {
    /// Applies a change to the state and sends its event to every page.
    pub fn apply(&self, f: impl FnOnce(&mut crate::state::DashState) -> Option<Event>) {
        self.apply_all(|s| f(s).into_iter().collect());
    }
}
