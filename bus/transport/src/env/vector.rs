//! `VecEnv`: the slots of a simulator serving `--envs N`, reset and stepped together in one
//! request on `sim/{env}/batch` (Gymnasium's vector environments), or split into one
//! [`RemoteEnv`] per slot whose calls are gathered into batches as they come.

use std::ops::Range;
use std::sync::mpsc;
use std::time::Duration;

use super::{EnvError, RemoteEnv};
use crate::BusError;
use crate::endpoints::{Pending, Querier};
use crate::keys::Name;
use crate::msg::{
    BatchActions, BatchReply, BatchRequest, EnvSpec, Observation, SlotReset, StepRequest,
    Transition,
};
use crate::session::Bus;

/// Slots of a vector environment in another process: all of them, or a range of them (so
/// several learners, in one process or many, can share one simulator).
///
/// [`VecEnv::step`] resets a slot whose episode ended on the call before instead of stepping it
/// (Gymnasium's "next step" autoreset), so every call steps or starts every slot. `step_async`
/// and `step_wait` split it, so a caller with two `VecEnv`s over halves of the slots steps one
/// half while it chooses the other's actions (double-buffered sampling).
#[derive(Debug)]
pub struct VecEnv {
    name: Name,
    spec: EnvSpec,
    batch: Querier<BatchRequest, BatchReply>,
    /// The first slot this client drives.
    base: u32,
    /// Per slot from `base`, `(episode, next t)` of its episode; `None` before its first reset
    /// or after its end.
    cursors: Vec<Option<(u64, u64)>>,
    in_flight: Option<Pending<BatchReply>>,
}

impl VecEnv {
    /// Connects to every slot of environment `name`, waiting up to `wait` for it to appear; each
    /// later call times out after `timeout`. Any simulator serves batches, one with a single
    /// slot too.
    pub fn connect(
        bus: &Bus,
        name: &Name,
        wait: Duration,
        timeout: Duration,
    ) -> Result<VecEnv, BusError> {
        VecEnv::connect_range(bus, name, None, wait, timeout)
    }

    /// Connects to slots `range` of environment `name` (all of them with `None`); a range past
    /// the simulator's slots is [`BusError::Config`].
    pub fn connect_range(
        bus: &Bus,
        name: &Name,
        range: Option<Range<u32>>,
        wait: Duration,
        timeout: Duration,
    ) -> Result<VecEnv, BusError> {
        let keys = bus.keys();
        let spec_key = keys.sim_spec(name);
        let spec = bus.get_waiting::<EnvSpec>(&spec_key, wait, timeout)?;
        let range = range.unwrap_or(0..spec.envs);
        if range.is_empty() || range.end > spec.envs {
            return Err(BusError::Config(format!(
                "slots {range:?} of {spec_key}: the simulator serves slots 0..{}",
                spec.envs
            )));
        }
        Ok(VecEnv {
            name: name.clone(),
            base: range.start,
            cursors: vec![None; range.len()],
            spec,
            batch: bus.querier(keys.sim_batch(name), timeout)?,
            in_flight: None,
        })
    }

    /// Number of slots this client drives.
    pub fn envs(&self) -> usize {
        self.cursors.len()
    }

    /// The slots this client drives.
    pub fn slots(&self) -> Range<u32> {
        self.base..self.base + self.cursors.len() as u32
    }

    /// The spec every slot shares (`envs` is the simulator's number of slots).
    pub fn spec(&self) -> &EnvSpec {
        &self.spec
    }

    /// The environment's name on the bus.
    pub fn name(&self) -> &Name {
        &self.name
    }

    /// Sends one batch as it is (no cursor bookkeeping: the slots' episodes are the caller's).
    pub fn call(&self, request: &BatchRequest) -> Result<BatchReply, BusError> {
        self.batch.call(request)
    }

    /// Resets every slot, the k-th with `seeds[k]` (all `None` when `seeds` is empty).
    pub fn reset(&mut self, seeds: &[Option<u64>]) -> Result<Vec<Observation>, EnvError> {
        if !seeds.is_empty() && seeds.len() != self.envs() {
            return Err(EnvError::InvalidAction(format!(
                "{} seeds for {} slots",
                seeds.len(),
                self.envs()
            )));
        }
        let request = BatchRequest {
            resets: self
                .slots()
                .enumerate()
                .map(|(k, slot)| SlotReset {
                    slot,
                    seed: seeds.get(k).copied().flatten(),
                })
                .collect(),
            ..BatchRequest::default()
        };
        self.send(&request)?;
        let reply = self.step_wait()?;
        Ok(reply
            .observations
            .into_iter()
            .map(|o| o.observation)
            .collect())
    }

    /// Steps every slot with its row of `actions`; a slot whose episode is over (or never began)
    /// is reset instead, its action ignored. The reply holds the reset slots' observations and
    /// the stepped slots' transitions, in slot order.
    pub fn step(&mut self, actions: &BatchActions) -> Result<BatchReply, EnvError> {
        self.step_async(actions)?;
        self.step_wait()
    }

    /// Sends [`VecEnv::step`]'s request without waiting for its reply.
    pub fn step_async(&mut self, actions: &BatchActions) -> Result<(), EnvError> {
        if actions.rows() != Some(self.envs()) {
            return Err(EnvError::InvalidAction(format!(
                "{:?} action rows for {} slots",
                actions.rows(),
                self.envs()
            )));
        }
        let mut request = BatchRequest::default();
        for (k, cursor) in self.cursors.iter().enumerate() {
            let slot = self.base + k as u32;
            match cursor {
                Some((episode, t)) => {
                    let action = actions.get(k);
                    self.spec
                        .actions
                        .check(&action)
                        .map_err(EnvError::InvalidAction)?;
                    request.steps.push(slot, *episode, *t, &action);
                }
                None => request.resets.push(SlotReset { slot, seed: None }),
            }
        }
        self.send(&request)
    }

    fn send(&mut self, request: &BatchRequest) -> Result<(), EnvError> {
        if self.in_flight.is_some() {
            return Err(EnvError::OutOfSync(
                "a batch is already on the wire: call step_wait first".to_owned(),
            ));
        }
        self.in_flight = Some(self.batch.send(request)?);
        Ok(())
    }

    /// Waits for the reply of the last [`VecEnv::step_async`], then moves the cursors to where it
    /// leaves the slots; a refusal is an error naming the slot.
    pub fn step_wait(&mut self) -> Result<BatchReply, EnvError> {
        let pending = self.in_flight.take().ok_or_else(|| {
            EnvError::OutOfSync("no batch on the wire: call step_async first".to_owned())
        })?;
        let reply = pending.wait()?;
        let key = self.batch_key();
        check(&reply, self.slots()).map_err(|m| remote(&key, self.base, &m))?;
        let index = |slot: u32| (slot - self.base) as usize;
        for o in &reply.observations {
            self.cursors[index(o.slot)] = Some((o.observation.episode, 0));
        }
        let steps = &reply.steps;
        for i in 0..steps.slots.len() {
            let done = steps.terminal[i] || steps.truncated[i];
            self.cursors[index(steps.slots[i])] =
                (!done).then(|| (steps.episodes[i], steps.ts[i] + 1));
        }
        if let Some(r) = reply.refused.first() {
            self.cursors[index(r.slot)] = None;
            return Err(EnvError::OutOfSync(format!(
                "slot {}: {}",
                r.slot, r.reason
            )));
        }
        Ok(reply)
    }

    /// One [`RemoteEnv`] per slot, for learners on threads of their own: calls that arrive while
    /// a batch is on the wire go together in the next one (a thread gathers them), so N
    /// learners stepping at once make one round trip, not N.
    pub fn into_slots(self) -> Result<Vec<RemoteEnv>, BusError> {
        let (jobs, queue) = mpsc::channel::<Job>();
        let key = self.batch_key();
        let slots = self.slots();
        let batch = self.batch;
        std::thread::Builder::new()
            .name(format!("batch-{}", self.name))
            .spawn(move || gather(&batch, &queue, &key))
            .map_err(|e| BusError::Thread {
                name: "batch".to_owned(),
                reason: e.to_string(),
            })?;
        Ok(slots
            .map(|slot| {
                let (answer, answers) = mpsc::channel();
                let link = SlotLink {
                    slot,
                    jobs: jobs.clone(),
                    answer,
                    answers,
                };
                RemoteEnv::slot(self.name.clone(), self.spec.clone(), link)
            })
            .collect())
    }

    fn batch_key(&self) -> String {
        format!("sim/{}/batch", self.name)
    }
}

/// What one slot asks for.
#[derive(Debug)]
enum Command {
    Reset(Option<u64>),
    Step(StepRequest),
}

/// What one slot gets back.
#[derive(Debug)]
enum Answer {
    Reset(Observation),
    Step(Transition),
}

type Reply = Result<Answer, BusError>;

#[derive(Debug)]
struct Job {
    slot: u32,
    command: Command,
    answer: mpsc::Sender<Reply>,
}

/// A slot's way to the gathering thread.
#[derive(Debug)]
pub(super) struct SlotLink {
    slot: u32,
    jobs: mpsc::Sender<Job>,
    answer: mpsc::Sender<Reply>,
    answers: mpsc::Receiver<Reply>,
}

impl SlotLink {
    pub(super) fn reset(&self, seed: Option<u64>) -> Result<Observation, BusError> {
        match self.call(Command::Reset(seed))? {
            Answer::Reset(obs) => Ok(obs),
            Answer::Step(_) => Err(self.lost("a transition for a reset")),
        }
    }

    pub(super) fn step(&self, request: StepRequest) -> Result<Transition, BusError> {
        match self.call(Command::Step(request))? {
            Answer::Step(tr) => Ok(tr),
            Answer::Reset(_) => Err(self.lost("an observation for a step")),
        }
    }

    fn call(&self, command: Command) -> Reply {
        let job = Job {
            slot: self.slot,
            command,
            answer: self.answer.clone(),
        };
        self.jobs
            .send(job)
            .map_err(|_| self.lost("no batching thread"))?;
        self.answers
            .recv()
            .map_err(|_| self.lost("the batching thread ended"))?
    }

    fn lost(&self, what: &str) -> BusError {
        BusError::Thread {
            name: format!("batch slot {}", self.slot),
            reason: what.to_owned(),
        }
    }
}

/// The gathering thread: waits for a call, takes every call queued behind it, sends them as one
/// batch and answers each. Ends when every slot is dropped.
fn gather(batch: &Querier<BatchRequest, BatchReply>, queue: &mpsc::Receiver<Job>, key: &str) {
    while let Ok(first) = queue.recv() {
        let mut jobs = vec![first];
        jobs.extend(queue.try_iter());
        let mut request = BatchRequest::default();
        let mut pending: Vec<Option<mpsc::Sender<Reply>>> = Vec::new();
        for job in jobs {
            let slot = job.slot as usize;
            if pending.len() <= slot {
                pending.resize(slot + 1, None);
            }
            match job.command {
                Command::Reset(seed) => request.resets.push(SlotReset {
                    slot: job.slot,
                    seed,
                }),
                Command::Step(s) => {
                    if !request.steps.push(job.slot, s.episode, s.t, &s.action) {
                        let reason = "the action's kind or size differs from the batch's";
                        let _ = job.answer.send(Err(remote(key, job.slot, reason)));
                        continue;
                    }
                }
            }
            pending[slot] = Some(job.answer);
        }
        let reply = batch.call(&request).and_then(|reply| {
            check(&reply, 0..pending.len() as u32)
                .map(|()| reply)
                .map_err(|m| remote(key, 0, &m))
        });
        let reply = match reply {
            Ok(reply) => reply,
            Err(e) => {
                for answer in pending.into_iter().flatten() {
                    let _ = answer.send(Err(e.clone()));
                }
                continue;
            }
        };
        let mut send = |slot: u32, r: Reply| {
            if let Some(answer) = pending.get_mut(slot as usize).and_then(Option::take) {
                let _ = answer.send(r);
            }
        };
        for o in reply.observations {
            send(o.slot, Ok(Answer::Reset(o.observation)));
        }
        for i in 0..reply.steps.slots.len() {
            send(reply.steps.slots[i], Ok(Answer::Step(reply.steps.get(i))));
        }
        for r in reply.refused {
            send(r.slot, Err(remote(key, r.slot, &r.reason)));
        }
        for (slot, answer) in pending.into_iter().enumerate() {
            if let Some(answer) = answer {
                let _ = answer.send(Err(remote(key, slot as u32, "the reply has no answer")));
            }
        }
    }
}

/// Checks that a reply's columns agree and name only slots in `slots` (it comes from another
/// process; indexing must not panic on it).
fn check(reply: &BatchReply, slots: Range<u32>) -> Result<(), String> {
    if reply.steps.rows().is_none() {
        return Err("malformed reply: the transition columns differ in length".to_owned());
    }
    let observed = reply.observations.iter().map(|o| o.slot);
    let mut all = observed
        .chain(reply.steps.slots.iter().copied())
        .chain(reply.refused.iter().map(|r| r.slot));
    match all.find(|s| !slots.contains(s)) {
        Some(s) => Err(format!("malformed reply: slot {s} is not one of {slots:?}")),
        None => Ok(()),
    }
}

fn remote(key: &str, slot: u32, reason: &str) -> BusError {
    BusError::Remote {
        key: format!("{key} slot {slot}"),
        message: reason.to_owned(),
    }
}
