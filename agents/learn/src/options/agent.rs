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

use skillbus_bus::msg::Action;

use crate::agent::Agent;
use crate::error::LearnError;
use crate::fourier::FourierBasis;
use crate::td::SmdpReturn;

use super::intra::intra_option_update;
use super::option::SkillOption;

/// Behaviour switches.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct OptionAgentConfig {
    /// Buffer the running option's own transitions and apply them only if the execution
    /// reaches its target (seed §3.3.1: "updates from unsuccessful on-policy trajectories"
    /// are ignored). Default true.
    pub discard_failed_runs: bool,
    /// Intra-option value updates of the task Q for admitted options that could have been
    /// executing. Not used by the seed's skill chaining; default false.
    pub intra_option_values: bool,
}

impl Default for OptionAgentConfig {
    fn default() -> OptionAgentConfig {
        OptionAgentConfig {
            discard_failed_runs: true,
            intra_option_values: false,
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
    /// Its target event fired: success.
    Triggered,
    /// s_max steps without reaching the target: failure.
    TimedOut,
    /// The task episode ended without the target: failure.
    EpisodeEnded,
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
    phi: Vec<f64>,
    phi_next: Vec<f64>,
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
            phi: vec![0.0; f],
            phi_next: vec![0.0; f],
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
        self.slots.push(Slot {
            option,
            action: None,
        });
        self.slots.len() - 1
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

    fn update_mask(&mut self, state: &[f64]) -> Result<(), LearnError> {
        for (k, &slot) in self.action_slot.iter().enumerate() {
            self.mask[self.primitives + k] = self.slots[slot].option.can_start(state)?;
        }
        Ok(())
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
        self.update_mask(state)?;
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

        // Every other option learns its policy off-policy from this transition.
        for (i, slot) in self.slots.iter_mut().enumerate() {
            if Some(i) != running {
                slot.option
                    .learn_off_policy(&s, a, reward, next_state, terminal)?;
            }
        }
        if self.cfg.intra_option_values {
            self.intra_option(&s, a, reward, next_state, terminal, running)?;
        }

        let mut ended = None;
        if let Some(mut run) = self.run.take() {
            let option = &mut self.slots[run.slot].option;
            let triggered = option.triggered(next_state, terminal)?;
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
            let reason = if triggered {
                Some(EndReason::Triggered)
            } else if terminal {
                Some(EndReason::EpisodeEnded)
            } else if ret.duration() >= option.max_steps() {
                Some(EndReason::TimedOut)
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
        let next_task = if terminal {
            self.top
                .step_smdp(reward_task, duration, next_state, true, None)?
        } else {
            self.update_mask(next_state)?;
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
            if Some(i) == running {
                continue;
            }
            let option = &mut self.slots[i].option;
            if !option.can_start(s)? || option.policy_mut().greedy(s)? != a {
                continue;
            }
            let terminates = option.triggered(next_state, terminal)?;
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
