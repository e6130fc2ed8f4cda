//! `agent redroom`: the Red Room robot's task-level learner (seed §6.1.1) against a remote
//! simulator. It sequences innate controllers (and, with skills from the library, the
//! manipulation skills stored for the room's object types), publishes every episode on
//! `metrics/{agent}/episodes` and every solved episode's whole trajectory on
//! `trajectories/{agent}/{episode}`; after learning it demonstrates its solution, has the CST
//! service segment the demonstrations and stores the skills in the library (seed §6.2).

use std::collections::BTreeMap;
use std::thread;
use std::time::{Duration, Instant};

use skillbus_bus::msg::{EpisodeStat, ModelLibrary, SegmentParams, SegmentRequest, SkillDef};
use skillbus_bus::{Bus, Env, Name};
use skillbus_controllers::RobotView;
use skillbus_library::params::Filter;
use skillbus_library::service::{ClientError, LibraryClient};
use skillbus_planner::acquire::{MANIPULATION_TAG, MAX_DECISIONS, whole_trajectory};
use skillbus_planner::{
    Episode, PlannerConfig, RunSeeds, SplineSkill, TaskAgent, acquired_skills, segmentable,
    transferable,
};

use super::{AgentError, Done, Remote, rate};

/// Where the agent's acquired skills come from.
#[derive(Debug, Clone, PartialEq)]
pub enum SkillSource {
    /// Innate controllers only.
    None,
    /// The library's manipulation skills for the room's object types, waiting up to `wait`
    /// for at least one to be stored.
    Library { wait: Duration },
}

/// The robot agent's settings.
#[derive(Debug, Clone, PartialEq)]
pub struct RedRoomRun {
    pub remote: Remote,
    pub skills: SkillSource,
    pub episodes: u64,
    /// Stop at the first solved episode (the time to first completion, seed Fig. 6.6).
    pub until_solved: bool,
    /// Demonstrations of the learned solution segmented into skills after learning (0: none).
    pub demos: u64,
    /// Seed and run index: episode e resets with `RunSeeds::new(seed, run).episode(e)`, as run
    /// `run` of `experiment redroom --seed {seed}` does in process.
    pub seed: u64,
    pub run: u64,
    /// Name under which episodes, trajectories and skills are published; the skills' id prefix.
    pub agent: String,
    /// CST's parameters (their seed is replaced by the run index).
    pub cst: SegmentParams,
    /// Longest wait for the CST service's reply and for each library request.
    pub service_timeout: Duration,
}

/// One episode as the agent reports it.
#[derive(Debug, Clone, PartialEq)]
pub struct RedRoomEpisode {
    /// `learn` or `demo`.
    pub phase: &'static str,
    pub seconds: f64,
    pub steps: u64,
    pub decisions: usize,
    /// Decisions that ran an acquired skill.
    pub skill_runs: usize,
    pub solved: bool,
}

/// What a whole run did.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RedRoomReport {
    /// Simulated minutes of each learning episode.
    pub minutes: Vec<f64>,
    /// Minutes up to the end of the first solved episode, if any.
    pub first_completion: Option<f64>,
    /// The skills taken from the library (their names).
    pub skills_used: Vec<String>,
    /// The skills stored after the demonstrations: (id, version, tags).
    pub stored: Vec<(String, u32, Vec<String>)>,
}

/// The header of the lines [`RedRoomRun::line`] makes.
pub const REDROOM_HEADER: &str =
    "episode  phase  minutes   steps  decisions  skills  solved  steps/s";

impl RedRoomRun {
    /// The printed line of an episode.
    pub fn line(d: &Done<'_, RedRoomEpisode>) -> String {
        let r = d.report;
        format!(
            "{:>7}  {:<5}  {:>7.2}  {:>6}  {:>9}  {:>6}  {:>6}  {:>7.0}",
            d.episode,
            r.phase,
            r.seconds / 60.0,
            r.steps,
            r.decisions,
            r.skill_runs,
            if r.solved { "yes" } else { "no" },
            d.steps_per_second
        )
    }

    /// Learns for every episode (publishing each), then demonstrates, segments and stores.
    ///
    /// # Errors
    /// The environment, CST service or library unreachable or refusing; no skills in the
    /// library within the wait.
    pub fn run(
        &self,
        bus: &Bus,
        mut on_episode: impl FnMut(&Done<'_, RedRoomEpisode>),
    ) -> Result<RedRoomReport, AgentError> {
        let mut env = self.remote.connect(bus)?;
        let spec = env.spec().clone();
        let env_name = self.remote.env.clone();
        let view = RobotView::from_spec(&spec).map_err(|e| AgentError::Robot(e.to_string()))?;
        let dt = spec.dt.filter(|dt| *dt > 0.0).ok_or_else(|| {
            AgentError::Robot(format!("env {env_name} states no step duration (dt)"))
        })?;
        let name = Name::new("agent", self.agent.clone())?;
        let library = LibraryClient::new(bus, self.service_timeout);
        let mut report = RedRoomReport::default();
        let (config, skills) = match &self.skills {
            SkillSource::None => (PlannerConfig::default(), Vec::new()),
            SkillSource::Library { wait } => {
                let kinds = view.kinds();
                let skills = wait_for_skills(&library, &kinds, *wait)?;
                tracing::info!(
                    "{} skills from the library for {}",
                    skills.len(),
                    kinds.join(", ")
                );
                let config = PlannerConfig {
                    prefer_skills: true,
                    ..PlannerConfig::default()
                };
                (config, skills)
            }
        };
        report.skills_used = skills.iter().map(|s| s.name.clone()).collect();
        let mut agent = TaskAgent::new(view, config, &skills, dt);
        let stats = bus.publisher::<EpisodeStat>(bus.keys().episodes(&name))?;
        let seeds = RunSeeds::new(self.seed, self.run);
        let mut elapsed = 0.0;
        let mut last_solved = false;
        for e in 0..self.episodes {
            let start = Instant::now();
            let obs = env.reset(Some(seeds.episode(e)))?;
            let ep = agent.run_episode(&mut env, obs.state, MAX_DECISIONS)?;
            let seconds = ep.seconds(dt);
            elapsed += seconds;
            report.minutes.push(seconds / 60.0);
            self.publish(bus, &stats, &name, "learn", e, &ep, seconds, &env_name)?;
            on_episode(&Done {
                run: 0,
                episode: e,
                steps_per_second: rate(ep.run.steps.len() as u64, start),
                report: &summary("learn", &ep, seconds),
            });
            last_solved = ep.solved;
            if ep.solved && report.first_completion.is_none() {
                report.first_completion = Some(elapsed / 60.0);
                if self.until_solved {
                    break;
                }
            }
        }
        if self.demos == 0 {
            return Ok(report);
        }
        if !last_solved {
            tracing::warn!("the last episode did not solve the task: no demonstrations");
            return Ok(report);
        }
        // Demonstrations of the learned solution: the model exploited, nothing new tried.
        let exploit = PlannerConfig {
            untried: -1e9,
            ..*agent.planner().config()
        };
        agent.planner_mut().set_config(exploit);
        let mut demos = Vec::with_capacity(self.demos as usize);
        for d in 0..self.demos {
            let start = Instant::now();
            let obs = env.reset(Some(seeds.demo(d)))?;
            let ep = agent.run_episode(&mut env, obs.state, MAX_DECISIONS)?;
            let seconds = ep.seconds(dt);
            self.publish(bus, &stats, &name, "demo", d, &ep, seconds, &env_name)?;
            on_episode(&Done {
                run: 0,
                episode: d,
                steps_per_second: rate(ep.run.steps.len() as u64, start),
                report: &summary("demo", &ep, seconds),
            });
            demos.push(ep);
        }
        let trajectories: Vec<_> = demos
            .iter()
            .enumerate()
            .map(|(d, ep)| segmentable(ep, &format!("demo-{d}"), name.as_str(), &env_name).0)
            .collect();
        let request = SegmentRequest {
            env: env_name.clone(),
            library: ModelLibrary::Env(env_name.clone()),
            trajectories: trajectories.clone(),
            params: SegmentParams {
                seed: self.run,
                ..self.cst.clone()
            },
            id_prefix: Some(name.to_string()),
        };
        let reply = crate::cst::segment(bus, &request, self.service_timeout)
            .map_err(|source| AgentError::Segment { source })?;
        tracing::info!(
            "CST ({}): {} skills from {} demonstrations",
            reply.service,
            reply.tree.skills.len(),
            trajectories.len()
        );
        for def in acquired_skills(&spec, &reply, &trajectories, name.as_str()) {
            let ack = library.put(&def).map_err(|source| AgentError::Store {
                id: def.id.clone(),
                source,
            })?;
            tracing::info!(skill = %def.id, version = ack.version, tags = ?def.tags, "stored");
            report.stored.push((def.id, ack.version, def.tags));
        }
        Ok(report)
    }

    /// Publishes an episode's statistics and, when solved, its trajectory (`learn-{e}` or
    /// `demo-{d}`).
    #[allow(clippy::too_many_arguments)]
    fn publish(
        &self,
        bus: &Bus,
        stats: &skillbus_bus::endpoints::Publisher<EpisodeStat>,
        name: &Name,
        phase: &str,
        index: u64,
        ep: &Episode,
        seconds: f64,
        env: &str,
    ) -> Result<(), AgentError> {
        let mut used: BTreeMap<&str, u32> = BTreeMap::new();
        for d in &ep.decisions {
            *used.entry(d.name.as_str()).or_default() += 1;
        }
        let episode = if phase == "demo" {
            self.episodes + index
        } else {
            index
        };
        stats.put(&EpisodeStat {
            interrupted: 0,
            agent: name.to_string(),
            run: u32::try_from(self.run).unwrap_or(u32::MAX),
            episode,
            ret: -seconds,
            steps: ep.run.steps.len() as u64,
            options_used: used.into_iter().map(|(k, v)| (k.to_owned(), v)).collect(),
        })?;
        if ep.solved {
            let id = Name::new("trajectory", format!("{phase}-{index}"))?;
            let t = whole_trajectory(ep, id.as_str(), name.as_str(), env);
            bus.put(&bus.keys().trajectory(name, &id), &t)?;
        }
        Ok(())
    }
}

fn summary(phase: &'static str, ep: &Episode, seconds: f64) -> RedRoomEpisode {
    RedRoomEpisode {
        phase,
        seconds,
        steps: ep.run.steps.len() as u64,
        decisions: ep.decisions.len(),
        skill_runs: ep
            .decisions
            .iter()
            .filter(|d| d.name.starts_with("skill("))
            .count(),
        solved: ep.solved,
    }
}

/// The library's manipulation skills for `kinds`, polling until there is at least one (a store
/// not up yet is waited for too) or `wait` has passed. Once some are found, one more poll a
/// second later must list the same skills, so a set still being stored is not taken half.
fn wait_for_skills(
    library: &LibraryClient,
    kinds: &[String],
    wait: Duration,
) -> Result<Vec<SplineSkill>, AgentError> {
    let filter = Filter {
        tag: Some(MANIPULATION_TAG.to_owned()),
        ..Filter::default()
    };
    let deadline = Instant::now() + wait;
    let mut previous: Option<Vec<SkillDef>> = None;
    loop {
        let found = match library.list_all(&filter) {
            Ok(records) => {
                let defs: Vec<SkillDef> = records.into_iter().map(|r| r.skill).collect();
                if transferable(&defs, Some(kinds)).is_empty() {
                    None
                } else {
                    Some(defs)
                }
            }
            Err(ClientError::NoStore { .. }) => None,
            Err(source) => {
                return Err(AgentError::Store {
                    id: "(listing)".into(),
                    source,
                });
            }
        };
        match (found, &previous) {
            (Some(defs), Some(prev)) if &defs == prev => {
                return Ok(transferable(&defs, Some(kinds)));
            }
            (found, _) => previous = found,
        }
        if Instant::now() >= deadline {
            return Err(AgentError::NoSkills {
                kinds: kinds.join(", "),
                wait,
            });
        }
        thread::sleep(Duration::from_secs(1));
    }
}
