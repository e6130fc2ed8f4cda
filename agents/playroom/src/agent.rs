//! The Continuous Playroom agent (seed §4.2.1–4.2.2): Sarsa(λ) at the task level over the 120
//! task features ([`crate::task_basis`], 10th-order independent basis) with the 13
//! primitive actions plus options, one option per effector–object target.
//!
//! * Options are created the first time a step moves an effector over an object (seed §4.2.1),
//!   or, for [`OptionKind::Optimal`], all 15 exist from the start. A new option joins the task
//!   action set at once with task Q = `option_initial_value` everywhere.
//! * An option may start wherever its effector is not over its object (the task policy is
//!   masked elsewhere); it runs until the effector is over the object, for at most
//!   `option.max_steps` steps, or until the task episode ends. Its policy acts over all 13
//!   actions (the library's τ, and the seed's random sample policy, draws from all 13).
//! * The task level gets one SMDP update per option execution (γ = 1: the summed reward over
//!   its duration, seed eq. 2.14) and one per primitive action.
//! * [`OptionKind::Selection`]: after every execution that reached its target, the option's
//!   trajectory goes to its session (at most `selection.per_episode` per task episode), and
//!   the commitment rule ([`crate::skill::Skill::end_execution`]) may move the option to the
//!   chosen abstraction.

use rand::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use skillbus_learn::Agent;
use skillbus_learn::td::SmdpReturn;
use skillbus_sim::playroom::features::differences_abstraction;
use skillbus_sim::playroom::{NUM_ACTIONS, OptionTarget, STATE_DIM};
use skillbus_wire::msg::{Abstraction, ActionSpace, EnvSpec};

use crate::config::PlayroomConfig;
use crate::error::PlayroomError;
use crate::kind::OptionKind;
use crate::policy::SkillPolicy;
use crate::sessions::SessionFactory;
use crate::skill::{NULL_ABSTRACTION, Skill, Switch};
use crate::task_basis::TaskBasis;

/// What changed during one episode.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct EpisodeChanges {
    /// Options created (target names), in order.
    pub created: Vec<String>,
    /// Commitments and switches of abstraction.
    pub switches: Vec<Switch>,
    /// Executions started per option (target name), options that ran at least once.
    pub used: Vec<(String, u32)>,
}

#[derive(Debug)]
struct Run {
    skill: usize,
    ret: SmdpReturn,
}

/// The Playroom agent of one option kind.
pub struct PlayroomAgent {
    cfg: PlayroomConfig,
    kind: OptionKind,
    library: Vec<Abstraction>,
    task: Agent<TaskBasis>,
    skills: Vec<Skill>,
    /// Per entry of [`OptionTarget::all`], its option.
    by_target: Vec<Option<usize>>,
    targets: Vec<OptionTarget>,
    sessions: Option<SessionFactory>,
    seeds: ChaCha8Rng,
    episode: u64,
    mask: Vec<bool>,
    running: Option<Run>,
    state: Vec<f64>,
    started: bool,
    used: Vec<u32>,
    changes: EpisodeChanges,
}

impl std::fmt::Debug for PlayroomAgent {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PlayroomAgent")
            .field("kind", &self.kind)
            .field("episode", &self.episode)
            .field("skills", &self.skills)
            .finish_non_exhaustive()
    }
}

impl PlayroomAgent {
    /// An agent for the Playroom described by `spec` (its library gives the task features,
    /// the pair abstractions and the selection candidates). `sessions` opens one selection
    /// session per option and is needed for [`OptionKind::Selection`] only.
    ///
    /// # Errors
    /// A spec that is not the Playroom's, bad parameters, or selection without sessions.
    pub fn new(
        spec: &EnvSpec,
        kind: OptionKind,
        cfg: PlayroomConfig,
        seed: u64,
        sessions: Option<SessionFactory>,
    ) -> Result<PlayroomAgent, PlayroomError> {
        cfg.validate()?;
        check_spec(spec)?;
        if kind == OptionKind::Selection && sessions.is_none() {
            return Err(PlayroomError::NoSessions);
        }
        let library = spec.abstractions.clone();
        find(&library, NULL_ABSTRACTION)?;
        let targets = OptionTarget::all();
        for t in &targets {
            find(&library, &t.name())?;
        }
        let mut seeds = ChaCha8Rng::seed_from_u64(seed);
        let basis = TaskBasis::new(cfg.task_features)?;
        let task = Agent::new(basis, NUM_ACTIONS, cfg.task.td(), seeds.next_u64())?;
        let mut agent = PlayroomAgent {
            cfg,
            kind,
            library,
            task,
            skills: Vec::new(),
            by_target: vec![None; targets.len()],
            targets,
            sessions,
            seeds,
            episode: 0,
            mask: vec![true; NUM_ACTIONS],
            running: None,
            state: Vec::new(),
            started: false,
            used: Vec::new(),
            changes: EpisodeChanges::default(),
        };
        if !kind.discovers() {
            for i in 0..agent.targets.len() {
                agent.create(i)?;
            }
            agent.changes.created.clear();
        }
        Ok(agent)
    }

    pub fn kind(&self) -> OptionKind {
        self.kind
    }

    pub fn config(&self) -> &PlayroomConfig {
        &self.cfg
    }

    /// The task-level learner (primitives, then options in creation order).
    pub fn task(&self) -> &Agent<TaskBasis> {
        &self.task
    }

    /// The options, in creation order (task action `13 + i` is option `i`).
    pub fn skills(&self) -> &[Skill] {
        &self.skills
    }

    /// The option of `target`, if created.
    pub fn skill(&self, target: OptionTarget) -> Option<&Skill> {
        let i = self.targets.iter().position(|t| *t == target)?;
        self.by_target[i].map(|k| &self.skills[k])
    }

    /// Episodes finished.
    pub fn episodes(&self) -> u64 {
        self.episode
    }

    /// The option executing now, if any.
    pub fn running(&self) -> Option<&Skill> {
        self.running.as_ref().map(|r| &self.skills[r.skill])
    }

    fn create(&mut self, target_index: usize) -> Result<(), PlayroomError> {
        let target = self.targets[target_index];
        let seed = self.seeds.next_u64();
        let o = &self.cfg.option;
        let actions = o.actions.of(target);
        let policy = match self.kind {
            OptionKind::None | OptionKind::Selection => SkillPolicy::learned(
                &differences_abstraction(),
                &actions,
                o.sarsa.with_alpha(o.alpha_none).td(),
                None,
                seed,
            )?,
            OptionKind::Given => SkillPolicy::learned(
                find(&self.library, &target.name())?,
                &actions,
                o.sarsa.td(),
                None,
                seed,
            )?,
            OptionKind::Optimal => SkillPolicy::Optimal(target),
        };
        let session = match (self.kind, self.sessions.as_mut()) {
            (OptionKind::Selection, Some(open)) => Some(open(target)?),
            (OptionKind::Selection, None) => return Err(PlayroomError::NoSessions),
            _ => None,
        };
        let skill = Skill::new(target, self.kind, policy, session, &self.cfg, self.episode)?;
        self.task.add_action(self.cfg.option_initial_value)?;
        self.by_target[target_index] = Some(self.skills.len());
        self.changes.created.push(target.name());
        self.skills.push(skill);
        self.used.push(0);
        self.mask.push(false);
        Ok(())
    }

    fn refresh_mask(&mut self, state: &[f64]) {
        for (k, skill) in self.skills.iter().enumerate() {
            self.mask[NUM_ACTIONS + k] = skill.can_start(state);
        }
    }

    /// Turns a task action into the primitive to execute, starting an option if needed.
    fn start(&mut self, task_action: usize, state: &[f64]) -> Result<u32, PlayroomError> {
        if task_action < NUM_ACTIONS {
            return Ok(task_action as u32);
        }
        let k = task_action - NUM_ACTIONS;
        self.used[k] += 1;
        let a = self.skills[k].begin(state)?;
        self.running = Some(Run {
            skill: k,
            ret: SmdpReturn::new(self.cfg.task.gamma),
        });
        Ok(a)
    }

    /// Starts an episode in `state`; returns the first primitive action. An option still
    /// running from an episode that was not ended is abandoned.
    ///
    /// # Errors
    /// A bad state.
    pub fn begin(&mut self, state: &[f64]) -> Result<u32, PlayroomError> {
        self.running = None;
        self.refresh_mask(state);
        let a = self.task.begin_masked(state, Some(&self.mask))?;
        let act = self.start(a, state)?;
        self.state.clear();
        self.state.extend_from_slice(state);
        self.started = true;
        Ok(act)
    }

    /// The last primitive action gave `reward` and led to `next_state`; `terminal` when the
    /// task ended there, `last` when the episode is cut there (step cap). Returns the next
    /// primitive action, `None` once the episode is over (terminal or last).
    ///
    /// # Errors
    /// No episode running, a bad state or reward, or a failed selection session.
    pub fn observe(
        &mut self,
        reward: f64,
        next_state: &[f64],
        terminal: bool,
        last: bool,
    ) -> Result<Option<u32>, PlayroomError> {
        if !self.started {
            return Err(skillbus_learn::LearnError::NotStarted.into());
        }
        let s = std::mem::take(&mut self.state);
        if self.kind.discovers() {
            for i in 0..self.targets.len() {
                let t = self.targets[i];
                if self.by_target[i].is_none() && !t.reached(&s) && t.reached(next_state) {
                    self.create(i)?;
                }
            }
        }
        let mut finished = None;
        if let Some(mut run) = self.running.take() {
            run.ret.add(reward);
            let skill = &mut self.skills[run.skill];
            let next = if skill.target().reached(next_state) {
                skill.step(next_state)?
            } else if terminal || last || run.ret.duration() >= self.cfg.option.max_steps {
                skill.cut(next_state)?;
                None
            } else {
                skill.step(next_state)?
            };
            if let Some(a) = next {
                self.running = Some(run);
                self.state.extend_from_slice(next_state);
                return Ok(Some(a));
            }
            let seed = self.seeds.next_u64();
            let switch = self.skills[run.skill].end_execution(
                self.episode,
                &self.library,
                &self.cfg,
                seed,
            )?;
            self.changes.switches.extend(switch);
            finished = Some(run.ret);
        }
        let (r, d) = finished.map_or((reward, 1), |ret| (ret.reward(), ret.duration()));
        self.refresh_mask(next_state);
        if terminal {
            self.task.step_smdp(r, d, next_state, true, None)?;
            self.started = false;
            return Ok(None);
        }
        let next = self
            .task
            .step_smdp(r, d, next_state, false, Some(&self.mask))?;
        let Some(a) = next.filter(|_| !last) else {
            self.task.control_mut().end_episode();
            self.started = false;
            return Ok(None);
        };
        let act = self.start(a, next_state)?;
        self.state.extend_from_slice(next_state);
        Ok(Some(act))
    }

    /// Ends the episode (after [`observe`](Self::observe) returned `None`): returns what
    /// changed and which options ran.
    pub fn end_episode(&mut self) -> EpisodeChanges {
        self.episode += 1;
        self.running = None;
        self.started = false;
        let mut changes = std::mem::take(&mut self.changes);
        changes.used = self
            .skills
            .iter()
            .zip(&self.used)
            .filter(|&(_, &n)| n > 0)
            .map(|(s, &n)| (s.name(), n))
            .collect();
        self.used.iter_mut().for_each(|n| *n = 0);
        changes
    }
}

fn find<'a>(library: &'a [Abstraction], name: &str) -> Result<&'a Abstraction, PlayroomError> {
    library
        .iter()
        .find(|a| a.name == name)
        .ok_or_else(|| PlayroomError::MissingAbstraction {
            name: name.to_owned(),
        })
}

fn check_spec(spec: &EnvSpec) -> Result<(), PlayroomError> {
    if spec.variables.len() != STATE_DIM {
        return Err(PlayroomError::NotPlayroom(format!(
            "{} state variables, the Playroom has {STATE_DIM}",
            spec.variables.len()
        )));
    }
    match &spec.actions {
        ActionSpace::Discrete { names } if names.len() == NUM_ACTIONS => Ok(()),
        _ => Err(PlayroomError::NotPlayroom(format!(
            "the Playroom has {NUM_ACTIONS} discrete actions"
        ))),
    }
}
