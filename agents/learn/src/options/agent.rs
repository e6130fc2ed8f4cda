//! An agent over primitive actions and options (seed §2.1.3, §3.3.1): a task-level Sarsa agent
//! whose action set grows as options are admitted, SMDP updates when an option finishes,
//! off-policy learning of every option's policy from every transition, and (optionally)
//! intra-option value updates of the options that could have been executing.
//!
//! Options are added as *gestating* (seed's gestation period: learning off-policy, not
//! executable) and later admitted with the initial value Q(s, o) the caller chooses (the seed
//! uses the maximum Q of the transitions that triggered the target during gestation).
//!
//! Driving it: `begin(s0)` gives the first primitive action; after executing it, `observe(r,
//! s', terminal)` returns the next primitive action (from the task policy or the running
//! option) and reports options that ended, with their start state, visited states and outcome,
//! for initiation-set learning.
//!
//! Skill trees (seed §3.2.2–3.2.3) need two links between options, both kept here: an option
//! may *target* another's initiation set (it succeeds on entering the set where that option can
//! start), and an option's initiation set may *exclude* others' (no overlap with its siblings
//! and ancestors). Every initiation classifier is evaluated once per visited state (the seed's
//! footnote to §3.2.3), and the effective sets of the state before and after the last step are
//! kept for the caller. Reaching a terminal (goal) state counts as success for every option:
//! the task's end subsumes every subgoal on the way to it.

use skillbus_wire::msg::Action;

use crate::agent::Agent;
use crate::error::LearnError;
use crate::fourier::FourierBasis;
use crate::td::SmdpReturn;

use super::intra::intra_option_update;
use super::option::SkillOption;

/// Behaviour switches.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OptionAgentConfig {
    /// Buffer the running option's own transitions and apply them only if the execution
    /// reaches its target (seed §3.3.1: "updates from unsuccessful on-policy trajectories"
    /// are ignored). Default true.
    pub discard_failed_runs: bool,
    /// Intra-option value updates of the task Q for admitted options that could have been
    /// executing. Not used by the seed's skill chaining; default false.
    pub intra_option_values: bool,
    /// Every option learns off-policy from every transition that starts outside the sets it
    /// must not overlap (its target's, its ancestors' and siblings'), not only from those that
    /// start inside its own initiation set (the seed's rule, the default false). With sets
    /// learned from a small neighbourhood outwards, the seed's rule confines an option's
    /// policy to that neighbourhood. This is each new slot's setting;
    /// [`OptionAgent::set_off_policy_everywhere`] changes it per slot.
    pub off_policy_everywhere: bool,
    /// κ: the task's update of Q(s, o) after a failed execution moves it at the start state s
    /// a fraction κ of the way to its target, whatever the task's α (not in the seed).
    pub failure_step: Option<f64>,
    /// The same after a successful execution (not in the seed).
    pub success_step: Option<f64>,
}

impl Default for OptionAgentConfig {
    fn default() -> OptionAgentConfig {
        OptionAgentConfig {
            discard_failed_runs: true,
            intra_option_values: false,
            off_policy_everywhere: false,
            failure_step: None,
            success_step: None,
        }
    }
}

/// What the task policy chose.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Choice {
    Primitive(u32),
    /// The option in this slot.
    Option(usize),
}

/// The primitive action to execute now, and the task-level choice it belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Decision {
    pub action: u32,
    pub choice: Choice,
}

impl Decision {
    /// The bus action.
    pub fn to_action(&self) -> Action {
        Action::Discrete(self.action)
    }
}

/// Why an option execution ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EndReason {
    /// Its target event fired (or the task reached a terminal state): success.
    Triggered,
    /// s_max steps without reaching the target: failure.
    TimedOut,
    /// The state left the option's effective initiation set before the target fired (only
    /// for slots set to [`end_outside`](OptionAgent::set_end_outside)): failure.
    LeftSet,
}

/// A finished option execution.
#[derive(Debug, Clone, PartialEq)]
pub struct OptionEnd {
    pub slot: usize,
    pub reason: EndReason,
    /// The states the option acted in, the start state first.
    pub states: Vec<Vec<f64>>,
    /// Discounted task reward accumulated.
    pub reward: f64,
}

impl OptionEnd {
    pub fn succeeded(&self) -> bool {
        self.reason == EndReason::Triggered
    }

    pub fn start_state(&self) -> &[f64] {
        self.states.first().map_or(&[], Vec::as_slice)
    }

    pub fn steps(&self) -> usize {
        self.states.len()
    }
}

/// Result of [`OptionAgent::observe`].
#[derive(Debug, Clone, PartialEq)]
pub struct Observed {
    /// The next primitive action, `None` when the episode is over.
    pub next: Option<Decision>,
    /// The option execution that ended at this step, if any.
    pub ended: Option<OptionEnd>,
}

#[derive(Debug)]
struct Slot {
    option: SkillOption,
    /// Index in the task action set once admitted.
    action: Option<usize>,
    /// Succeeds on entering this slot's (effective) initiation set instead of by its own
    /// termination condition.
    target: Option<usize>,
    /// Slots whose initiation sets this one's must not overlap.
    excluded: Vec<usize>,
    /// Learns off-policy from outside its own set (see
    /// [`OptionAgentConfig::off_policy_everywhere`], the default for new slots).
    everywhere: bool,
    /// An execution ends, failed, on a step out of the option's effective set.
    end_outside: bool,
    /// The task may start the option only within this distance of one of its positive
    /// examples (inside its set); its set as a target and exclusion is unchanged.
    start_distance: Option<f64>,
}

/// How an option is linked to the others in a skill tree.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct OptionLinks {
    /// The slot whose initiation set is this option's target (seed §3.2.2: T = Î of the
    /// option it chains to); `None` uses the option's own termination condition.
    pub target: Option<usize>,
    /// Slots whose initiation sets are removed from this one's (seed §3.2.3: siblings and
    /// ancestors). Only slots added earlier may be named.
    pub excluded: Vec<usize>,
}

/// A slot taken out of an agent by [`OptionAgent::into_options`].
#[derive(Debug)]
pub struct TakenOption {
    pub option: SkillOption,
    pub links: OptionLinks,
    /// Whether it had been admitted to the task's action set.
    pub admitted: bool,
}

/// Transitions of the running option (state, action, option reward, next state, absorbing).
#[derive(Debug, Default)]
struct Run {
    slot: usize,
    ret: Option<SmdpReturn>,
    states: Vec<Vec<f64>>,
    pending: Vec<(usize, u32, f64, bool)>, // (index into states, action, r_o, absorbing)
    last_next: Vec<f64>,
}

/// Task-level Sarsa over primitives and admitted options.
#[derive(Debug)]
pub struct OptionAgent {
    top: Agent<FourierBasis>,
    primitives: usize,
    slots: Vec<Slot>,
    /// Task action index − primitives → slot.
    action_slot: Vec<usize>,
    cfg: OptionAgentConfig,
    run: Option<Run>,
    state: Vec<f64>,
    action: u32,
    started: bool,
    mask: Vec<bool>,
    /// Raw classifier outputs at the current state, one per slot.
    raw: Vec<bool>,
    /// Effective initiation sets (classifier minus exclusions) at the state before the last
    /// step and at the current state.
    init_before: Vec<bool>,
    init_now: Vec<bool>,
    /// Outside every set the slot must not overlap, at the state before the last step and at
    /// the current state (where it learns with `off_policy_everywhere`).
    clear_before: Vec<bool>,
    clear_now: Vec<bool>,
    phi: Vec<f64>,
    phi_next: Vec<f64>,
    /// Per slot, the first slot with the same deterministic abstraction: options in one group
    /// share φ(s) and φ(s′) each step instead of encoding them again.
    group: Vec<usize>,
    /// Per group representative: φ(s), φ(s′), and how many of the two are current (0–2).
    shared_phi: Vec<Vec<f64>>,
    shared_next: Vec<Vec<f64>>,
    shared_have: Vec<u8>,
}

/// Slot `i`'s effective initiation set from every classifier's raw verdict: its own, unless it
/// overlaps an option it must not (its siblings and ancestors, seed §3.2.3).
fn effective(raw: &[bool], i: usize, excluded: &[usize]) -> bool {
    raw[i] && clear_of(raw, excluded)
}

/// Whether none of the `excluded` slots' raw verdicts holds.
fn clear_of(raw: &[bool], excluded: &[usize]) -> bool {
    !excluded.iter().any(|&j| raw[j])
}

impl OptionAgent {
    /// Wraps a task agent whose actions are the primitive actions.
    pub fn new(top: Agent<FourierBasis>, cfg: OptionAgentConfig) -> OptionAgent {
        let primitives = top.actions();
        let f = top.encoder().len();
        OptionAgent {
            top,
            primitives,
            slots: Vec::new(),
            action_slot: Vec::new(),
            cfg,
            run: None,
            state: Vec::new(),
            action: 0,
            started: false,
            mask: vec![true; primitives],
            raw: Vec::new(),
            init_before: Vec::new(),
            init_now: Vec::new(),
            clear_before: Vec::new(),
            clear_now: Vec::new(),
            phi: vec![0.0; f],
            phi_next: vec![0.0; f],
            group: Vec::new(),
            shared_phi: Vec::new(),
            shared_next: Vec::new(),
            shared_have: Vec::new(),
        }
    }

    pub fn task(&self) -> &Agent<FourierBasis> {
        &self.top
    }

    pub fn task_mut(&mut self) -> &mut Agent<FourierBasis> {
        &mut self.top
    }

    pub fn primitives(&self) -> usize {
        self.primitives
    }

    /// Number of option slots (gestating and admitted).
    pub fn options(&self) -> usize {
        self.slots.len()
    }

    fn slot(&self, slot: usize) -> Result<&Slot, LearnError> {
        self.slots.get(slot).ok_or(LearnError::UnknownOption {
            slot,
            slots: self.slots.len(),
        })
    }

    pub fn option(&self, slot: usize) -> Result<&SkillOption, LearnError> {
        Ok(&self.slot(slot)?.option)
    }

    pub fn option_mut(&mut self, slot: usize) -> Result<&mut SkillOption, LearnError> {
        let slots = self.slots.len();
        self.slots
            .get_mut(slot)
            .map(|s| &mut s.option)
            .ok_or(LearnError::UnknownOption { slot, slots })
    }

    /// The task action index of an admitted option.
    pub fn action_of(&self, slot: usize) -> Result<Option<usize>, LearnError> {
        Ok(self.slot(slot)?.action)
    }

    /// Adds a gestating option (learns off-policy, not executable); returns its slot.
    pub fn add_option(&mut self, option: SkillOption) -> usize {
        let map = option.policy().abstraction();
        let index = self.slots.len();
        let group = if map.is_random() {
            index
        } else {
            self.slots
                .iter()
                .position(|s| s.option.policy().abstraction() == map)
                .map_or(index, |j| self.group[j])
        };
        let f = option.policy().q().features();
        self.group.push(group);
        self.shared_phi.push(vec![0.0; f]);
        self.shared_next.push(vec![0.0; f]);
        self.shared_have.push(0);
        self.slots.push(Slot {
            option,
            action: None,
            target: None,
            excluded: Vec::new(),
            everywhere: self.cfg.off_policy_everywhere,
            end_outside: false,
            start_distance: None,
        });
        self.raw.push(false);
        self.init_before.push(false);
        self.init_now.push(false);
        self.clear_before.push(false);
        self.clear_now.push(false);
        self.slots.len() - 1
    }

    /// [`add_option`](Self::add_option) with its links to earlier options. Mid-episode, its
    /// initiation set at the current state is evaluated at once.
    ///
    /// # Errors
    /// A link to a slot that does not exist yet, or a bad current state.
    pub fn add_linked_option(
        &mut self,
        option: SkillOption,
        links: OptionLinks,
    ) -> Result<usize, LearnError> {
        let slots = self.slots.len();
        let bad = links
            .target
            .into_iter()
            .chain(links.excluded.iter().copied());
        for slot in bad {
            if slot >= slots {
                return Err(LearnError::UnknownOption { slot, slots });
            }
        }
        let i = self.add_option(option);
        self.slots[i].target = links.target;
        self.slots[i].excluded = links.excluded;
        if self.started {
            let raw = self.slots[i].option.can_start(&self.state)?;
            self.raw[i] = raw;
            let clear = clear_of(&self.raw, &self.slots[i].excluded);
            self.init_now[i] = raw && clear;
            self.init_before[i] = raw && clear;
            self.clear_now[i] = clear;
            self.clear_before[i] = clear;
        }
        Ok(i)
    }

    /// The links of an option.
    ///
    /// # Errors
    /// An unknown slot.
    pub fn links(&self, slot: usize) -> Result<OptionLinks, LearnError> {
        let s = self.slot(slot)?;
        Ok(OptionLinks {
            target: s.target,
            excluded: s.excluded.clone(),
        })
    }

    /// Whether each slot's effective initiation set contains the current state (the state
    /// the next action is taken in).
    pub fn initiation_now(&self) -> &[bool] {
        &self.init_now
    }

    /// Whether the task policy may choose some admitted option at the current state.
    pub fn option_available(&self) -> bool {
        self.mask[self.primitives..].iter().any(|&m| m)
    }

    /// The same for the state the last observed step started from.
    pub fn initiation_before(&self) -> &[bool] {
        &self.init_before
    }

    /// Takes every option out, in slot order, with its links and whether it was admitted
    /// (to give pre-learned options to a fresh agent).
    pub fn into_options(self) -> Vec<TakenOption> {
        self.slots
            .into_iter()
            .map(|s| TakenOption {
                admitted: s.action.is_some(),
                links: OptionLinks {
                    target: s.target,
                    excluded: s.excluded,
                },
                option: s.option,
            })
            .collect()
    }

    /// Whether `slot` learns off-policy from every transition outside the sets it must not
    /// overlap (`true`) or only from those inside its own set (the seed's rule), from now on;
    /// new slots follow [`OptionAgentConfig::off_policy_everywhere`].
    ///
    /// # Errors
    /// An unknown slot.
    pub fn set_off_policy_everywhere(&mut self, slot: usize, on: bool) -> Result<(), LearnError> {
        self.slot(slot)?;
        self.slots[slot].everywhere = on;
        Ok(())
    }

    /// Whether `slot` learns off-policy from outside its own set (see
    /// [`set_off_policy_everywhere`](Self::set_off_policy_everywhere)).
    ///
    /// # Errors
    /// An unknown slot.
    pub fn off_policy_everywhere(&self, slot: usize) -> Result<bool, LearnError> {
        Ok(self.slot(slot)?.everywhere)
    }

    /// Whether an execution of `slot` ends, failed, on a step that leaves its effective
    /// initiation set (before its target fires), from now on. Off for new slots: the seed's
    /// options end at their target or after s_max steps.
    ///
    /// # Errors
    /// An unknown slot.
    pub fn set_end_outside(&mut self, slot: usize, on: bool) -> Result<(), LearnError> {
        self.slot(slot)?;
        self.slots[slot].end_outside = on;
        Ok(())
    }

    /// Whether `slot`'s executions end outside its set (see
    /// [`set_end_outside`](Self::set_end_outside)).
    ///
    /// # Errors
    /// An unknown slot.
    pub fn end_outside(&self, slot: usize) -> Result<bool, LearnError> {
        Ok(self.slot(slot)?.end_outside)
    }

    /// Where the task may start `slot` from now on: inside its effective set and, with
    /// `Some(d)`, within `d` (raw state) of one of its positive examples; `None` (new slots):
    /// anywhere in its set. Only starting changes: its set as another option's target, as an
    /// exclusion and for its own learning stays as it is.
    ///
    /// # Errors
    /// An unknown slot, or a distance that is negative or not finite.
    pub fn set_start_distance(&mut self, slot: usize, d: Option<f64>) -> Result<(), LearnError> {
        self.slot(slot)?;
        if let Some(d) = d
            && !(d.is_finite() && d >= 0.0)
        {
            return Err(LearnError::Parameter {
                name: "start distance",
                value: d,
                reason: "must be finite and ≥ 0",
            });
        }
        self.slots[slot].start_distance = d;
        Ok(())
    }

    /// `slot`'s start distance (see [`set_start_distance`](Self::set_start_distance)).
    ///
    /// # Errors
    /// An unknown slot.
    pub fn start_distance(&self, slot: usize) -> Result<Option<f64>, LearnError> {
        Ok(self.slot(slot)?.start_distance)
    }

    /// Adds the option in `slot` to the task action set with Q(s, o) = `initial_value`
    /// everywhere; returns its task action index.
    ///
    /// # Errors
    /// An unknown or already admitted slot.
    pub fn admit(&mut self, slot: usize, initial_value: f64) -> Result<usize, LearnError> {
        if self.slot(slot)?.action.is_some() {
            return Err(LearnError::AlreadyAdmitted { slot });
        }
        let a = self.top.add_action(initial_value)?;
        self.slots[slot].action = Some(a);
        self.action_slot.push(slot);
        self.mask.push(false);
        Ok(a)
    }

    /// Q(state, ·) over the task actions (primitives, then admitted options).
    ///
    /// # Errors
    /// A bad state.
    pub fn task_values(&mut self, state: &[f64]) -> Result<Vec<f64>, LearnError> {
        self.top.values(state)
    }

    /// The option running now, if any.
    pub fn running(&self) -> Option<usize> {
        self.run.as_ref().map(|r| r.slot)
    }

    /// The admitted options (slots) whose effective initiation set contains `state`, the
    /// running episode untouched: e.g. whether a learned tree covers a task's start state.
    ///
    /// # Errors
    /// A bad state.
    pub fn available_at(&mut self, state: &[f64]) -> Result<Vec<usize>, LearnError> {
        let raw = self
            .slots
            .iter_mut()
            .map(|s| s.option.can_start(state))
            .collect::<Result<Vec<bool>, LearnError>>()?;
        Ok((0..self.slots.len())
            .filter(|&i| {
                self.slots[i].action.is_some() && effective(&raw, i, &self.slots[i].excluded)
            })
            .collect())
    }

    /// Evaluates every initiation classifier once at `state` (the new current state), the
    /// effective sets, whether each slot is clear of the sets it must not overlap, and the task
    /// action mask.
    fn refresh_initiation(&mut self, state: &[f64]) -> Result<(), LearnError> {
        std::mem::swap(&mut self.init_before, &mut self.init_now);
        std::mem::swap(&mut self.clear_before, &mut self.clear_now);
        for (raw, slot) in self.raw.iter_mut().zip(self.slots.iter_mut()) {
            *raw = slot.option.can_start(state)?;
        }
        for (i, slot) in self.slots.iter().enumerate() {
            self.clear_now[i] = clear_of(&self.raw, &slot.excluded);
            self.init_now[i] = self.raw[i] && self.clear_now[i];
        }
        for (k, &slot) in self.action_slot.iter().enumerate() {
            let s = &mut self.slots[slot];
            self.mask[self.primitives + k] = self.init_now[slot]
                && s.start_distance
                    .is_none_or(|d| s.option.initiation_mut().near_positive(state, d));
        }
        Ok(())
    }

    /// Whether slot `i`'s target fired on a step into `state` (initiation sets already
    /// refreshed at `state`).
    fn target_fired(&self, i: usize, state: &[f64], terminal: bool) -> Result<bool, LearnError> {
        if terminal {
            return Ok(true);
        }
        match self.slots[i].target {
            Some(j) => Ok(self.init_now[j]),
            None => self.slots[i].option.triggered(state, terminal),
        }
    }

    /// Turns a task action into the primitive to execute, starting an option if needed.
    fn start(&mut self, task_action: usize, state: &[f64]) -> Result<Decision, LearnError> {
        if task_action < self.primitives {
            let a = task_action as u32;
            return Ok(Decision {
                action: a,
                choice: Choice::Primitive(a),
            });
        }
        let slot = self.action_slot[task_action - self.primitives];
        let a = self.slots[slot].option.policy_mut().act(state)?;
        let gamma = self.top.control().config().gamma;
        self.run = Some(Run {
            slot,
            ret: Some(SmdpReturn::new(gamma)),
            ..Run::default()
        });
        Ok(Decision {
            action: a,
            choice: Choice::Option(slot),
        })
    }

    /// Starts an episode in `state`; returns the first primitive action. An option still
    /// running from an earlier, cut episode is abandoned without a report.
    ///
    /// # Errors
    /// A bad state.
    pub fn begin(&mut self, state: &[f64]) -> Result<Decision, LearnError> {
        self.run = None;
        self.refresh_initiation(state)?;
        self.init_before.clone_from(&self.init_now);
        self.clear_before.clone_from(&self.clear_now);
        let a = self.top.begin_masked(state, Some(&self.mask))?;
        let d = self.start(a, state)?;
        self.state.clear();
        self.state.extend_from_slice(state);
        self.action = d.action;
        self.started = true;
        Ok(d)
    }

    /// The executed primitive action gave `reward` and led to `next_state`; returns the next
    /// primitive action (or `None` at the end of the episode) and any option that ended.
    ///
    /// # Errors
    /// No episode running, or a bad state/reward.
    pub fn observe(
        &mut self,
        reward: f64,
        next_state: &[f64],
        terminal: bool,
    ) -> Result<Observed, LearnError> {
        if !self.started {
            return Err(LearnError::NotStarted);
        }
        let s = std::mem::take(&mut self.state);
        let a = self.action;
        let running = self.run.as_ref().map(|r| r.slot);

        // Initiation sets at s' (those at s become `init_before`); then every other option
        // whose set contains s learns its policy off-policy from this transition (seed §3.3.1:
        // updates outside it are ignored), or with `off_policy_everywhere` every other option
        // whose excluded sets do not contain s.
        self.refresh_initiation(next_state)?;
        self.shared_have.iter_mut().for_each(|h| *h = 0);
        for i in 0..self.slots.len() {
            let learns = if self.slots[i].everywhere {
                self.clear_before[i]
            } else {
                self.init_before[i]
            };
            if Some(i) != running && learns {
                let triggered = self.target_fired(i, next_state, terminal)?;
                let absorbing = triggered || terminal;
                let g = self.group[i];
                if self.shared_have[g] == 0 {
                    self.slots[g]
                        .option
                        .policy_mut()
                        .encode_into(&s, &mut self.shared_phi[g])?;
                    self.shared_have[g] = 1;
                }
                if !absorbing && self.shared_have[g] < 2 {
                    self.slots[g]
                        .option
                        .policy_mut()
                        .encode_into(next_state, &mut self.shared_next[g])?;
                    self.shared_have[g] = 2;
                }
                let option = &mut self.slots[i].option;
                let r_o = option.reward(reward, triggered);
                let next = (!absorbing).then_some(&self.shared_next[g][..]);
                option
                    .policy_mut()
                    .learn_encoded(&self.shared_phi[g], next, a, r_o, 1)?;
            }
        }
        if self.cfg.intra_option_values {
            self.intra_option(&s, a, reward, next_state, terminal, running)?;
        }

        let mut ended = None;
        if let Some(mut run) = self.run.take() {
            let triggered = self.target_fired(run.slot, next_state, terminal)?;
            let left = self.slots[run.slot].end_outside && !self.init_now[run.slot];
            let option = &mut self.slots[run.slot].option;
            let r_o = option.reward(reward, triggered);
            let absorbing = triggered || terminal;
            run.states.push(s.clone());
            if self.cfg.discard_failed_runs {
                run.pending.push((run.states.len() - 1, a, r_o, absorbing));
                run.last_next.clear();
                run.last_next.extend_from_slice(next_state);
            } else {
                option
                    .policy_mut()
                    .learn(&s, a, r_o, next_state, absorbing)?;
            }
            let mut ret = run.ret.unwrap_or_else(|| SmdpReturn::new(1.0));
            ret.add(reward);
            run.ret = Some(ret);
            // A terminal step counts as triggered (see the module docs).
            let reason = if triggered {
                Some(EndReason::Triggered)
            } else if ret.duration() >= option.max_steps() {
                Some(EndReason::TimedOut)
            } else if left {
                Some(EndReason::LeftSet)
            } else {
                None
            };
            match reason {
                None => {
                    let next = option.policy_mut().act(next_state)?;
                    let slot = run.slot;
                    self.run = Some(run);
                    self.state.extend_from_slice(next_state);
                    self.action = next;
                    return Ok(Observed {
                        next: Some(Decision {
                            action: next,
                            choice: Choice::Option(slot),
                        }),
                        ended: None,
                    });
                }
                Some(reason) => {
                    if reason == EndReason::Triggered && self.cfg.discard_failed_runs {
                        replay(option, &run)?;
                    }
                    ended = Some((reason, run, ret));
                }
            }
        }

        let (reward_task, duration) = match &ended {
            Some((_, _, ret)) => (ret.reward(), ret.duration()),
            None => (reward, 1),
        };
        let kappa = match &ended {
            Some((EndReason::TimedOut | EndReason::LeftSet, _, _)) => self.cfg.failure_step,
            Some((EndReason::Triggered, _, _)) => self.cfg.success_step,
            None => None,
        };
        if let Some(k) = kappa {
            self.top.control_mut().normalize_next(k);
        }
        let next_task = if terminal {
            self.top
                .step_smdp(reward_task, duration, next_state, true, None)?
        } else {
            self.top
                .step_smdp(reward_task, duration, next_state, false, Some(&self.mask))?
        };
        let ended = ended.map(|(reason, run, ret)| OptionEnd {
            slot: run.slot,
            reason,
            states: run.states,
            reward: ret.reward(),
        });
        let next = match next_task {
            None => {
                self.started = false;
                None
            }
            Some(t) => {
                let d = self.start(t, next_state)?;
                self.state.extend_from_slice(next_state);
                self.action = d.action;
                Some(d)
            }
        };
        Ok(Observed { next, ended })
    }

    fn intra_option(
        &mut self,
        s: &[f64],
        a: u32,
        reward: f64,
        next_state: &[f64],
        terminal: bool,
        running: Option<usize>,
    ) -> Result<(), LearnError> {
        self.top.encode_into(s, &mut self.phi)?;
        if !terminal {
            self.top.encode_into(next_state, &mut self.phi_next)?;
        }
        let gamma = self.top.control().config().gamma;
        let steps = self.top.control().step_sizes().to_vec();
        for i in 0..self.slots.len() {
            let Some(task_action) = self.slots[i].action else {
                continue;
            };
            if Some(i) == running || !self.init_before[i] {
                continue;
            }
            let terminates = self.target_fired(i, next_state, terminal)?;
            let option = &mut self.slots[i].option;
            if option.policy_mut().greedy(s)? != a {
                continue;
            }
            intra_option_update(
                self.top.control_mut().q_mut(),
                &steps,
                &self.phi,
                (!terminal).then_some(&self.phi_next[..]),
                task_action,
                reward,
                gamma,
                terminates,
                None,
            )?;
        }
        Ok(())
    }
}

/// Applies the buffered transitions of a successful execution, in order.
fn replay(option: &mut SkillOption, run: &Run) -> Result<(), LearnError> {
    for &(idx, a, r_o, absorbing) in &run.pending {
        let next = run
            .states
            .get(idx + 1)
            .map_or(&run.last_next[..], Vec::as_slice);
        option
            .policy_mut()
            .learn(&run.states[idx], a, r_o, next, absorbing)?;
    }
    Ok(())
}
