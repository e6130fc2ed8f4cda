//! [`DashState`]: what the dashboard knows of the running system, and the [`Event`]s that
//! change it. No I/O and bounded: at most [`Limits`] agents, points per curve (a full curve
//! is halved, every other point kept), skills and service answers; transitions are drawn at
//! most every [`Limits::world_interval_ms`] per environment, however fast they come.

use std::collections::BTreeMap;

use serde::Serialize;
use skillbus_bus::msg::{
    EnvSpec, EpisodeStat, Geometry, ProcessInfo, SegmentReply, SelectionReply, SkillDef, Transition,
};

use crate::heatmap::{Heatmap, heatmap};

/// How much the dashboard keeps.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Limits {
    pub agents: usize,
    pub points_per_agent: usize,
    pub skills: usize,
    pub services: usize,
    pub trail: usize,
    pub world_interval_ms: u64,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            agents: 64,
            points_per_agent: 20_000,
            skills: 2_000,
            services: 50,
            trail: 300,
            world_interval_ms: 50,
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ProcessView {
    pub role: String,
    pub instance: String,
    /// What the process said of itself (`None` until it answers).
    pub info: Option<ProcessInfo>,
}

/// One point of a learning curve: episode, return, steps.
pub type Point = [f64; 3];

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AgentView {
    pub episode: u64,
    pub t: u64,
    pub x: f64,
    pub y: f64,
    pub heading: Option<f64>,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WorldView {
    pub env: String,
    pub kind: String,
    pub geometry: Geometry,
    pub agent: Option<AgentView>,
    /// The agent's positions in the current episode, oldest first.
    pub trail: Vec<[f64; 2]>,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SkillView {
    pub id: String,
    pub name: String,
    pub version: u32,
    pub env: String,
    pub parent: Option<String>,
    pub abstraction: String,
    pub tags: Vec<String>,
    pub agent: String,
    pub note: String,
    pub created_ms: u64,
    /// Its initiation set over the env's `x`, `y` (other variables at 0), when drawable.
    pub heatmap: Option<Heatmap>,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ServiceView {
    /// `abstraction` or `cst`.
    pub service: String,
    pub instance: String,
    pub time_ms: u64,
    pub summary: String,
    pub detail: serde_json::Value,
}

/// Messages taken and refused.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize)]
pub struct Status {
    pub messages: u64,
    /// Undecodable messages per key.
    pub bad: BTreeMap<String, u64>,
    /// Transitions not drawn (decimation).
    pub decimated: u64,
}

/// Everything, as a new page gets it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Snapshot {
    pub namespace: String,
    pub processes: Vec<ProcessView>,
    pub curves: BTreeMap<String, Vec<Point>>,
    pub worlds: BTreeMap<String, WorldView>,
    pub skills: Vec<SkillView>,
    pub services: Vec<ServiceView>,
    pub status: Status,
}

/// A change, as the page applies it.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum Event {
    Snapshot(Snapshot),
    Process { process: ProcessView },
    Left { role: String, instance: String },
    Episode { agent: String, point: Point },
    World { world: WorldView },
    Agent { env: String, agent: AgentView },
    Skill { skill: SkillView },
    Service { entry: ServiceView },
    Status { status: Status },
}

struct World {
    view: WorldView,
    x: usize,
    y: usize,
    heading: Option<usize>,
    last_drawn_ms: Option<u64>,
}

/// The dashboard's model.
#[derive(Default)]
pub struct DashState {
    limits: Limits,
    namespace: String,
    processes: BTreeMap<(String, String), ProcessView>,
    curves: BTreeMap<String, Vec<Point>>,
    specs: BTreeMap<String, EnvSpec>,
    worlds: BTreeMap<String, World>,
    skills: BTreeMap<String, SkillView>,
    skill_defs: BTreeMap<String, SkillDef>,
    services: Vec<ServiceView>,
    status: Status,
}

impl std::fmt::Debug for DashState {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("DashState")
            .field("processes", &self.processes.len())
            .field("curves", &self.curves.len())
            .field("worlds", &self.worlds.len())
            .field("skills", &self.skills.len())
            .finish_non_exhaustive()
    }
}

impl DashState {
    pub fn new(namespace: &str, limits: Limits) -> DashState {
        DashState {
            limits,
            namespace: namespace.to_owned(),
            ..DashState::default()
        }
    }

    pub fn snapshot(&self) -> Snapshot {
        Snapshot {
            namespace: self.namespace.clone(),
            processes: self.processes.values().cloned().collect(),
            curves: self.curves.clone(),
            worlds: self
                .worlds
                .iter()
                .map(|(k, w)| (k.clone(), w.view.clone()))
                .collect(),
            skills: self.skills.values().cloned().collect(),
            services: self.services.clone(),
            status: self.status.clone(),
        }
    }

    /// The environments seen (in transitions or skills) whose spec is not known.
    pub fn wants_spec(&self, env: &str) -> bool {
        !self.specs.contains_key(env)
    }

    pub fn status(&self) -> &Status {
        &self.status
    }

    /// A process joined (`info` may come later, with [`DashState::process_info`]).
    pub fn joined(&mut self, role: &str, instance: &str) -> Event {
        let view = self
            .processes
            .entry((role.to_owned(), instance.to_owned()))
            .or_insert_with(|| ProcessView {
                role: role.to_owned(),
                instance: instance.to_owned(),
                info: None,
            });
        Event::Process {
            process: view.clone(),
        }
    }

    /// What a live process said of itself; `None` when it left meanwhile or said it before.
    pub fn process_info(&mut self, info: ProcessInfo) -> Option<Event> {
        let view = self
            .processes
            .get_mut(&(info.role.clone(), info.instance.clone()))?;
        if view.info.as_ref() == Some(&info) {
            return None;
        }
        view.info = Some(info);
        Some(Event::Process {
            process: view.clone(),
        })
    }

    pub fn left(&mut self, role: &str, instance: &str) -> Event {
        self.processes
            .remove(&(role.to_owned(), instance.to_owned()));
        Event::Left {
            role: role.to_owned(),
            instance: instance.to_owned(),
        }
    }

    /// An episode statistic of `agent` (the key's name).
    pub fn episode(&mut self, agent: &str, s: &EpisodeStat) -> Option<Event> {
        self.status.messages += 1;
        if !self.curves.contains_key(agent) && self.curves.len() >= self.limits.agents {
            return None;
        }
        let curve = self.curves.entry(agent.to_owned()).or_default();
        let point = [s.episode as f64, s.ret, s.steps as f64];
        curve.push(point);
        if curve.len() > self.limits.points_per_agent {
            let kept: Vec<Point> = curve.iter().step_by(2).copied().collect();
            *curve = kept;
            // A halved curve is sent whole again.
            return Some(Event::Snapshot(self.snapshot()));
        }
        Some(Event::Episode {
            agent: agent.to_owned(),
            point,
        })
    }

    /// `env`'s spec: its world (when it has geometry and `x`, `y`) and the heatmaps of its
    /// skills.
    pub fn spec(&mut self, env: &str, spec: EnvSpec) -> Vec<Event> {
        let mut out = Vec::new();
        let var = |n: &str| spec.variables.iter().position(|v| v.name == n);
        if let (Some(geometry), Some(x), Some(y)) = (spec.geometry.clone(), var("x"), var("y")) {
            let world = World {
                view: WorldView {
                    env: env.to_owned(),
                    kind: spec.kind.clone(),
                    geometry,
                    agent: None,
                    trail: Vec::new(),
                },
                heading: var("heading"),
                x,
                y,
                last_drawn_ms: None,
            };
            out.push(Event::World {
                world: world.view.clone(),
            });
            self.worlds.insert(env.to_owned(), world);
        }
        for s in self.skills.values_mut().filter(|s| s.env == env) {
            if s.heatmap.is_none() {
                s.heatmap = self.skill_defs.get(&s.id).and_then(|d| heatmap(d, &spec));
                if s.heatmap.is_some() {
                    out.push(Event::Skill { skill: s.clone() });
                }
            }
        }
        self.specs.insert(env.to_owned(), spec);
        out
    }

    /// A transition of `env` at `now_ms`: the trail follows every one; the agent is drawn
    /// at most every `world_interval_ms`, and at each episode's first and last step.
    pub fn transition(&mut self, env: &str, t: &Transition, now_ms: u64) -> Option<Event> {
        self.status.messages += 1;
        let Some(w) = self.worlds.get_mut(env) else {
            self.status.decimated += 1;
            return None;
        };
        let (Some(&x), Some(&y)) = (t.next_state.get(w.x), t.next_state.get(w.y)) else {
            return None;
        };
        let new_episode = w.view.agent.as_ref().is_none_or(|a| a.episode != t.episode);
        if new_episode {
            w.view.trail.clear();
            if let (Some(&x0), Some(&y0)) = (t.state.get(w.x), t.state.get(w.y)) {
                w.view.trail.push([x0, y0]);
            }
        }
        if w.view.trail.len() >= self.limits.trail {
            w.view.trail.remove(0);
        }
        w.view.trail.push([x, y]);
        let agent = AgentView {
            episode: t.episode,
            t: t.t + 1,
            x,
            y,
            heading: w.heading.and_then(|h| t.next_state.get(h).copied()),
        };
        w.view.agent = Some(agent.clone());
        let due = w
            .last_drawn_ms
            .is_none_or(|l| now_ms.saturating_sub(l) >= self.limits.world_interval_ms);
        if !(due || new_episode || t.done()) {
            self.status.decimated += 1;
            return None;
        }
        w.last_drawn_ms = Some(now_ms);
        Some(Event::Agent {
            env: env.to_owned(),
            agent,
        })
    }

    /// A skill announced (the latest version of each id is kept).
    pub fn skill(&mut self, def: SkillDef) -> Option<Event> {
        self.status.messages += 1;
        if let Some(old) = self.skills.get(&def.id)
            && old.version >= def.version
        {
            return None;
        }
        if !self.skills.contains_key(&def.id) && self.skills.len() >= self.limits.skills {
            return None;
        }
        let view = SkillView {
            id: def.id.clone(),
            name: def.name.clone(),
            version: def.version,
            env: def.env.clone(),
            parent: def.parent.clone(),
            abstraction: def.abstraction.name.clone(),
            tags: def.tags.clone(),
            agent: def.provenance.agent.clone(),
            note: def.provenance.note.clone(),
            created_ms: def.created_ms,
            heatmap: self
                .specs
                .get(&def.env)
                .and_then(|spec| heatmap(&def, spec)),
        };
        self.skills.insert(def.id.clone(), view.clone());
        self.skill_defs.insert(def.id.clone(), def);
        Some(Event::Skill { skill: view })
    }

    /// An abstraction-selection answer.
    pub fn selection(&mut self, instance: &str, r: &SelectionReply, now_ms: u64) -> Event {
        let chosen = r.chosen_score().map_or("?", |s| s.name.as_str());
        let mut ranking: Vec<(&str, f64)> = r
            .scores
            .iter()
            .map(|s| (s.name.as_str(), s.posterior))
            .collect();
        ranking.sort_by(|a, b| b.1.total_cmp(&a.1));
        let detail = serde_json::json!({
            "chosen": chosen,
            "confidence": r.confidence,
            "trajectories": r.trajectories,
            "samples": r.samples,
            "ranking": ranking.iter().map(|(n, p)| serde_json::json!({"name": n, "posterior": p})).collect::<Vec<_>>(),
        });
        self.service(ServiceView {
            service: "abstraction".into(),
            instance: instance.to_owned(),
            time_ms: now_ms,
            summary: format!(
                "chose {chosen} (posterior {:.3}) after {} trajectories",
                r.confidence, r.trajectories
            ),
            detail,
        })
    }

    /// A CST segmentation.
    pub fn segmentation(&mut self, instance: &str, r: &SegmentReply, now_ms: u64) -> Event {
        let detail = serde_json::json!({
            "trajectories": r.segments.iter().map(|t| serde_json::json!({
                "trajectory": t.trajectory,
                "segments": t.segments.iter().map(|s| serde_json::json!({
                    "start": s.start, "end": s.end, "model": s.model, "skill": s.skill,
                })).collect::<Vec<_>>(),
            })).collect::<Vec<_>>(),
            "skills": r.tree.skills.len(),
            "env": r.tree.env,
        });
        let segments: usize = r.segments.iter().map(|t| t.segments.len()).sum();
        self.service(ServiceView {
            service: "cst".into(),
            instance: instance.to_owned(),
            time_ms: now_ms,
            summary: format!(
                "{} trajectories of {} into {segments} segments, a tree of {} skills",
                r.segments.len(),
                r.tree.env,
                r.tree.skills.len()
            ),
            detail,
        })
    }

    /// A message on `key` that did not decode.
    pub fn bad(&mut self, key: &str) -> Event {
        *self.status.bad.entry(key.to_owned()).or_default() += 1;
        Event::Status {
            status: self.status.clone(),
        }
    }

    fn service(&mut self, entry: ServiceView) -> Event {
        self.status.messages += 1;
        if self.services.len() >= self.limits.services {
            self.services.remove(0);
        }
        self.services.push(entry.clone());
        Event::Service { entry }
    }
}
