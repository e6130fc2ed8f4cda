//! One Playroom option (seed §4.2.1): move an effector over an object. It can start wherever
//! the effector is not already over the object, ends when it is (success) or after a step cap
//! (failure), and learns its policy per its [`OptionKind`]. With abstraction selection, each
//! execution is recorded as a trajectory (full states, option reward −1 per step) for the
//! option's selection session (the first `selection.per_episode` of each task episode), and
//! the commitment rule may switch the option's abstraction.

use skillbus_abstraction::{Commitment, Decision, SelectionSession};
use skillbus_sim::playroom::OptionTarget;
use skillbus_wire::msg::{Abstraction, Action, Trajectory};

use crate::config::PlayroomConfig;
use crate::error::PlayroomError;
use crate::kind::OptionKind;
use crate::policy::{OPTION_STEP_REWARD, SkillPolicy};

/// A change of abstraction made by the commitment rule.
#[derive(Debug, Clone, PartialEq)]
pub struct Switch {
    /// Option target name (`eye-red_button`, …).
    pub option: String,
    /// Abstraction before (`differences` when first committing).
    pub from: String,
    pub to: String,
    /// The selection's confidence in `to`.
    pub confidence: f64,
    /// Sample trajectories the selection had seen.
    pub trajectories: u64,
    /// Task episode (from 0) in which it happened.
    pub episode: u64,
    /// The option went back to the policy it had learned in `to` before
    /// ([`crate::SelectionSettings::resume`]) rather than starting one from the fit.
    pub resumed: bool,
}

/// The selection side of an option.
struct Selecting {
    session: Box<dyn SelectionSession>,
    commitment: Commitment,
    /// The execution being recorded.
    recording: Option<Trajectory>,
    /// Task episode of the last sample trajectory sent, and how many were sent in it.
    sent: (u64, u64),
    /// Policies of library abstractions switched away from, to resume on a switch back.
    shelf: Vec<SkillPolicy>,
}

impl std::fmt::Debug for Selecting {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Selecting")
            .field("commitment", &self.commitment)
            .finish_non_exhaustive()
    }
}

/// A Playroom option.
#[derive(Debug)]
pub struct Skill {
    target: OptionTarget,
    kind: OptionKind,
    policy: SkillPolicy,
    selecting: Option<Selecting>,
    /// Task episode (from 0) it was created in.
    created: u64,
    executions: u64,
    successes: u64,
    switches: Vec<Switch>,
    /// The primitive action just taken by the running execution.
    action: u32,
}

impl Skill {
    /// A new option for `target` with `policy`; `session` for [`OptionKind::Selection`].
    ///
    /// # Errors
    /// A bad decision rule.
    pub fn new(
        target: OptionTarget,
        kind: OptionKind,
        policy: SkillPolicy,
        session: Option<Box<dyn SelectionSession>>,
        cfg: &PlayroomConfig,
        created: u64,
    ) -> Result<Skill, PlayroomError> {
        let selecting = match session {
            Some(session) => Some(Selecting {
                session,
                commitment: Commitment::new(cfg.selection.rule)?,
                recording: None,
                sent: (0, 0),
                shelf: Vec::new(),
            }),
            None => None,
        };
        Ok(Skill {
            target,
            kind,
            policy,
            selecting,
            created,
            executions: 0,
            successes: 0,
            switches: Vec::new(),
            action: 0,
        })
    }

    pub fn target(&self) -> OptionTarget {
        self.target
    }

    /// `eye-red_button`, …
    pub fn name(&self) -> String {
        self.target.name()
    }

    pub fn kind(&self) -> OptionKind {
        self.kind
    }

    pub fn policy(&self) -> &SkillPolicy {
        &self.policy
    }

    /// Name of the abstraction the option learns in now.
    pub fn abstraction(&self) -> &str {
        self.policy.abstraction()
    }

    /// The abstraction the commitment rule committed to (library index), if any.
    pub fn committed(&self) -> Option<usize> {
        self.selecting.as_ref().and_then(|s| s.commitment.current())
    }

    pub fn created(&self) -> u64 {
        self.created
    }

    pub fn executions(&self) -> u64 {
        self.executions
    }

    pub fn successes(&self) -> u64 {
        self.successes
    }

    /// Every commitment and switch so far, oldest first.
    pub fn switches(&self) -> &[Switch] {
        &self.switches
    }

    /// The primitive action the running execution took last (its next one, once
    /// [`step`](Self::step) returned it), if an execution ran.
    pub fn last_action(&self) -> Option<u32> {
        (self.executions > 0).then_some(self.action)
    }

    /// I_o: the option may start wherever its effector is not over its object.
    pub fn can_start(&self, state: &[f64]) -> bool {
        !self.target.reached(state)
    }

    /// Starts an execution in `state`; returns the first primitive action.
    ///
    /// # Errors
    /// A bad state.
    pub fn begin(&mut self, state: &[f64]) -> Result<u32, PlayroomError> {
        self.executions += 1;
        let a = self.policy.begin(state)?;
        if let Some(s) = &mut self.selecting {
            s.recording = Some(Trajectory {
                id: format!("{}-{}", self.target.name(), self.executions),
                source: "playroom-agent".into(),
                env: "playroom".into(),
                states: vec![state.to_vec()],
                actions: Vec::new(),
                rewards: Vec::new(),
                terminal: false,
                modes: vec![],
            });
        }
        self.action = a;
        Ok(a)
    }

    fn record(&mut self, next_state: &[f64], reached: bool) {
        if let Some(t) = self.selecting.as_mut().and_then(|s| s.recording.as_mut()) {
            t.actions.push(Action::Discrete(self.action));
            t.rewards.push(OPTION_STEP_REWARD);
            t.states.push(next_state.to_vec());
            t.terminal = reached;
        }
    }

    /// The running execution's last action led to `next_state`; returns the next action, or
    /// `None` when the target is reached (the execution then succeeded and is over).
    ///
    /// # Errors
    /// A bad state.
    pub fn step(&mut self, next_state: &[f64]) -> Result<Option<u32>, PlayroomError> {
        let reached = self.target.reached(next_state);
        self.record(next_state, reached);
        let next = self.policy.step(next_state, reached)?;
        if reached {
            self.successes += 1;
        }
        if let Some(a) = next {
            self.action = a;
        }
        Ok(next)
    }

    /// Stops the running execution in `next_state` without reaching the target (its step
    /// was the last).
    ///
    /// # Errors
    /// A bad state.
    pub fn cut(&mut self, next_state: &[f64]) -> Result<(), PlayroomError> {
        self.record(next_state, false);
        self.policy.cut(next_state)
    }

    /// After an execution ended (reached or cut): sends its trajectory to the selection
    /// session (only if it reached the target, unless `cfg.selection.reached_only` is off,
    /// and only the first `cfg.selection.per_episode` such trajectories of each task episode)
    /// and, from task episode `cfg.selection.after_episodes` on, applies the commitment rule
    /// to the new ranking; on a commitment or switch the option continues in the chosen
    /// abstraction of `library` with the selection's fit as its initial Q (seed §4.2.2), or,
    /// with `cfg.selection.resume`, with the policy it learned there before if it was there.
    /// Returns the switch, if one happened. A no-op for options without selection.
    ///
    /// # Errors
    /// The session failed, or the chosen abstraction cannot be learned in.
    pub fn end_execution(
        &mut self,
        episodes_done: u64,
        library: &[Abstraction],
        cfg: &PlayroomConfig,
        seed: u64,
    ) -> Result<Option<Switch>, PlayroomError> {
        let Some(s) = &mut self.selecting else {
            return Ok(None);
        };
        let Some(t) = s.recording.take() else {
            return Ok(None);
        };
        if t.rewards.is_empty() || (cfg.selection.reached_only && !t.terminal) {
            return Ok(None);
        }
        if s.sent.0 != episodes_done {
            s.sent = (episodes_done, 0);
        }
        if cfg.selection.per_episode.is_some_and(|cap| s.sent.1 >= cap) {
            return Ok(None);
        }
        s.sent.1 += 1;
        let selection = s.session.add(&t)?;
        if episodes_done < cfg.selection.after_episodes {
            return Ok(None);
        }
        let to = match s.commitment.update(&selection.ranking) {
            Decision::Commit(i) | Decision::Switch { to: i, .. } => i,
            Decision::Wait | Decision::Keep(_) => return Ok(None),
        };
        let abstraction = library
            .get(to)
            .filter(|a| a.name == selection.name())
            .ok_or_else(|| PlayroomError::MissingAbstraction {
                name: selection.name().to_owned(),
            })?;
        let shelved = s
            .shelf
            .iter()
            .position(|p| p.abstraction() == abstraction.name)
            .filter(|_| cfg.selection.resume)
            .map(|i| s.shelf.swap_remove(i));
        let resumed = shelved.is_some();
        let policy = match shelved {
            Some(p) => p,
            None => {
                let td = cfg
                    .option
                    .sarsa
                    .with_alpha(option_alpha(abstraction, cfg))
                    .td();
                SkillPolicy::learned(
                    abstraction,
                    &cfg.option.actions.of(self.target),
                    td,
                    Some(&selection.initial),
                    seed,
                )?
            }
        };
        let switch = Switch {
            option: self.target.name(),
            from: self.policy.abstraction().to_owned(),
            to: abstraction.name.clone(),
            confidence: selection.confidence,
            trajectories: selection.ranking.trajectories,
            episode: episodes_done,
            resumed,
        };
        let old = std::mem::replace(&mut self.policy, policy);
        if cfg.selection.resume && library.iter().any(|a| a.name == old.abstraction()) {
            s.shelf.push(old);
        }
        self.switches.push(switch.clone());
        Ok(Some(switch))
    }
}

/// α of an option learning in `abstraction` (seed §4.2.2): the `differences` abstraction of
/// "no abstraction" gets `alpha_none`, the library's `null` abstraction (the 120 task features)
/// `alpha_null`, and every other (two-variable) abstraction the option rate.
pub fn option_alpha(abstraction: &Abstraction, cfg: &PlayroomConfig) -> f64 {
    match abstraction.name.as_str() {
        NONE_ABSTRACTION => cfg.option.alpha_none,
        NULL_ABSTRACTION => cfg.option.alpha_null,
        _ => cfg.option.sarsa.alpha,
    }
}

/// Name of [`skillbus_sim::playroom::features::differences_abstraction`].
pub const NONE_ABSTRACTION: &str = "differences";
/// Name of the library's null abstraction.
pub const NULL_ABSTRACTION: &str = "null";
