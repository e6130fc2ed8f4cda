//! Foxglove views of a recording, derived while it is written, beside the raw channels (which
//! Foxglove and Lichtblick cannot decode: they are CBOR). No I/O: [`Views`] turns each raw
//! message into JSON messages on derived channels, and says when it needs an environment's
//! spec (the recorder asks `sim/{env}/spec` and hands the answer to [`Views::spec`]).
//!
//! Derived channels (topics start with `/`, so they never collide with a bus key; replay never
//! publishes them):
//! * `/scene/{env}/world` (`foxglove.SceneUpdate`): the environment's geometry, once its spec
//!   is known, at the start of every file, and again at most once a second at an episode's
//!   start (so a player that seeks finds it);
//! * `/scene/{env}` (`foxglove.SceneUpdate`): the agent and its trail, from the transitions,
//!   at most every [`ViewConfig::scene_interval_ns`] of recorded time, and always at an
//!   episode's first and last step;
//! * `/metrics/{agent}/episodes` (`skillbus.EpisodeStat`, JSON): each episode statistic with
//!   a `timestamp`, for the Plot panel;
//! * `/log` (`foxglove.Log`): joins and leaves of processes, specs fetched or not, and
//!   messages the views could not decode.

pub mod scene;
pub mod schemas;
pub mod types;

use std::collections::{HashMap, HashSet};

use serde::Serialize;
use skillbus_bus::codec;
use skillbus_bus::msg::{EnvSpec, EpisodeStat, Transition};

use scene::Scene;
use schemas::Schema;
use types::{INFO, Log, Time, WARNING};

/// The log channel.
pub const LOG_TOPIC: &str = "/log";
/// Recorded time between two tries to fetch a spec that could not be fetched.
pub const SPEC_RETRY_NS: u64 = 10_000_000_000;
const WORLD_EVERY_NS: u64 = 1_000_000_000;

/// How the views are made.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ViewConfig {
    /// Least recorded time between two scenes of one environment (0: every transition).
    pub scene_interval_ns: u64,
}

impl Default for ViewConfig {
    /// 30 scenes a second.
    fn default() -> Self {
        ViewConfig {
            scene_interval_ns: 1_000_000_000 / 30,
        }
    }
}

/// One message of a derived channel.
#[derive(Debug, Clone)]
pub struct Derived {
    pub topic: String,
    pub schema: Schema,
    pub json: Vec<u8>,
    /// The log time: that of the message it was derived from.
    pub time_ns: u64,
}

impl Derived {
    fn new(topic: String, schema: Schema, value: &impl Serialize, time_ns: u64) -> Option<Derived> {
        serde_json::to_vec(value).ok().map(|json| Derived {
            topic,
            schema,
            json,
            time_ns,
        })
    }

    /// A `foxglove.Log` line on [`LOG_TOPIC`].
    pub fn log(level: u8, message: String, time_ns: u64) -> Option<Derived> {
        let line = Log {
            timestamp: Time::from_ns(time_ns),
            level,
            message,
            name: "skillbus record".to_owned(),
            file: String::new(),
            line: 0,
        };
        Derived::new(LOG_TOPIC.to_owned(), schemas::LOG, &line, time_ns)
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum SpecState {
    Asked,
    Failed { at_ns: u64 },
    Known,
}

#[derive(Debug)]
struct EnvView {
    spec: SpecState,
    scene: Option<Scene>,
    last_scene_ns: Option<u64>,
    last_world_ns: Option<u64>,
}

/// The views of one recording.
#[derive(Debug, Default)]
pub struct Views {
    config: ViewConfig,
    envs: HashMap<String, EnvView>,
    /// Topics already reported as undecodable (once each).
    warned: HashSet<String>,
}

#[derive(Serialize)]
struct StatJson<'a> {
    timestamp: Time,
    agent: &'a str,
    run: u32,
    episode: u64,
    ret: f64,
    steps: u64,
    options_used: Vec<OptionUse<'a>>,
}

#[derive(Serialize)]
struct OptionUse<'a> {
    skill: &'a str,
    count: u32,
}

impl Views {
    pub fn new(config: ViewConfig) -> Views {
        Views {
            config,
            ..Views::default()
        }
    }

    /// The derived messages of a raw message on `topic` (relative key) with skillbus schema
    /// `schema` received at `time_ns`, and the env whose spec is wanted, if any.
    pub fn message(
        &mut self,
        topic: &str,
        schema: Option<&str>,
        payload: &[u8],
        time_ns: u64,
    ) -> (Vec<Derived>, Option<String>) {
        if let Some(env) = env_of_transitions(topic) {
            return match codec::decode::<Transition>(schema, payload) {
                Ok(t) => self.transition(env, &t, time_ns),
                Err(e) => (self.undecodable(topic, &e, time_ns), None),
            };
        }
        if let Some(agent) = agent_of_episodes(topic) {
            return match codec::decode::<EpisodeStat>(schema, payload) {
                Ok(s) => (episode(agent, &s, time_ns).into_iter().collect(), None),
                Err(e) => (self.undecodable(topic, &e, time_ns), None),
            };
        }
        (Vec::new(), None)
    }

    /// The answer to a wanted spec: the env's world once it is known, and a log line.
    pub fn spec(
        &mut self,
        env: &str,
        spec: Result<&EnvSpec, String>,
        time_ns: u64,
    ) -> Vec<Derived> {
        let Some(view) = self.envs.get_mut(env) else {
            return Vec::new();
        };
        match spec {
            Ok(spec) => {
                view.spec = SpecState::Known;
                view.scene = Scene::new(env, spec);
                let drawn = if view.scene.is_some() {
                    "drawn on /scene"
                } else {
                    "no geometry to draw"
                };
                let mut out: Vec<Derived> = Derived::log(
                    INFO,
                    format!("env {env}: spec of a {} ({drawn})", spec.kind),
                    time_ns,
                )
                .into_iter()
                .collect();
                out.extend(world(env, view, time_ns));
                out
            }
            Err(reason) => {
                view.spec = SpecState::Failed { at_ns: time_ns };
                Derived::log(
                    WARNING,
                    format!("env {env}: no spec ({reason}); its scene waits"),
                    time_ns,
                )
                .into_iter()
                .collect()
            }
        }
    }

    /// A join or leave of the process with liveliness key `key`, as a log line.
    pub fn alive(&mut self, key: &str, joined: bool, time_ns: u64) -> Option<Derived> {
        let what = if joined { "joined" } else { "left" };
        Derived::log(
            INFO,
            format!("{} {what}", key.strip_prefix("alive/").unwrap_or(key)),
            time_ns,
        )
    }

    /// Forgets what was written (a new file begins: each env's world is written again).
    pub fn restart(&mut self) {
        self.warned.clear();
        for v in self.envs.values_mut() {
            v.last_scene_ns = None;
            v.last_world_ns = None;
        }
    }

    fn transition(
        &mut self,
        env: &str,
        t: &Transition,
        time_ns: u64,
    ) -> (Vec<Derived>, Option<String>) {
        let mut wanted = None;
        let view = self.envs.entry(env.to_owned()).or_insert_with(|| {
            wanted = Some(env.to_owned());
            EnvView {
                spec: SpecState::Asked,
                scene: None,
                last_scene_ns: None,
                last_world_ns: None,
            }
        });
        if let SpecState::Failed { at_ns } = view.spec
            && time_ns.saturating_sub(at_ns) >= SPEC_RETRY_NS
        {
            view.spec = SpecState::Asked;
            wanted = Some(env.to_owned());
        }
        let mut out = Vec::new();
        let first = t.t == 0;
        let Some(scene) = view.scene.as_mut() else {
            return (out, wanted);
        };
        // The trail follows every state, drawn or not.
        if first {
            scene.push(t.episode, &t.state);
        }
        if !scene.push(t.episode, &t.next_state) {
            return (out, wanted);
        }
        let due = view
            .last_scene_ns
            .is_none_or(|s| time_ns.saturating_sub(s) >= self.config.scene_interval_ns);
        let world_due = match view.last_world_ns {
            None => true,
            Some(w) => first && time_ns.saturating_sub(w) >= WORLD_EVERY_NS,
        };
        if world_due {
            out.extend(world(env, view, time_ns));
        }
        if first || due || t.done() {
            let update = view
                .scene
                .as_ref()
                .and_then(|s| s.agent(Time::from_ns(time_ns)));
            if let Some(d) = update.and_then(|u| {
                Derived::new(format!("/scene/{env}"), schemas::SCENE_UPDATE, &u, time_ns)
            }) {
                view.last_scene_ns = Some(time_ns);
                out.push(d);
            }
        }
        (out, wanted)
    }

    fn undecodable(&mut self, topic: &str, e: &codec::CodecError, time_ns: u64) -> Vec<Derived> {
        if !self.warned.insert(topic.to_owned()) {
            return Vec::new();
        }
        Derived::log(
            WARNING,
            format!(
                "{topic}: a message the views cannot decode ({e}); recorded as it came, not drawn"
            ),
            time_ns,
        )
        .into_iter()
        .collect()
    }
}

fn world(env: &str, view: &mut EnvView, time_ns: u64) -> Option<Derived> {
    let scene = view.scene.as_ref()?;
    view.last_world_ns = Some(time_ns);
    Derived::new(
        format!("/scene/{env}/world"),
        schemas::SCENE_UPDATE,
        &scene.world(Time::from_ns(time_ns)),
        time_ns,
    )
}

fn episode(agent: &str, s: &EpisodeStat, time_ns: u64) -> Option<Derived> {
    let json = StatJson {
        timestamp: Time::from_ns(time_ns),
        agent: &s.agent,
        run: s.run,
        episode: s.episode,
        ret: s.ret,
        steps: s.steps,
        options_used: s
            .options_used
            .iter()
            .map(|(skill, count)| OptionUse {
                skill,
                count: *count,
            })
            .collect(),
    };
    Derived::new(
        format!("/metrics/{agent}/episodes"),
        schemas::EPISODE_STAT,
        &json,
        time_ns,
    )
}

/// `sim/{env}/transitions` → `env`.
fn env_of_transitions(topic: &str) -> Option<&str> {
    let env = topic.strip_prefix("sim/")?.strip_suffix("/transitions")?;
    (!env.is_empty() && !env.contains('/')).then_some(env)
}

/// `metrics/{agent}/episodes` → `agent`.
fn agent_of_episodes(topic: &str) -> Option<&str> {
    let agent = topic.strip_prefix("metrics/")?.strip_suffix("/episodes")?;
    (!agent.is_empty() && !agent.contains('/')).then_some(agent)
}
