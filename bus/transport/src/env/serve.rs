//! `serve_env` and `serve_envs`: expose one [`Env`], or many as the slots of a vector
//! environment, on `sim/{env}/{spec,reset,step,batch}`, and publish what they do on
//! `sim/{env}/transitions` (single steps) and `sim/{env}/batches` (batches).

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};

use super::{Env, EnvError};
use crate::BusError;
use crate::endpoints::{Publisher, Queryable, Request};
use crate::keys::Name;
use crate::msg::{
    BatchReply, BatchRequest, EnvSpec, Observation, Reset, SlotObservation, SlotRefusal,
    StepRequest, Transition,
};
use crate::session::Bus;

/// An environment being served. Dropping it withdraws it from the bus.
#[derive(Debug)]
pub struct ServedEnv {
    _spec: Queryable<EnvSpec, EnvSpec>,
    _single: Option<(
        Queryable<Reset, Observation>,
        Queryable<StepRequest, Transition>,
    )>,
    _batch: Queryable<BatchRequest, BatchReply>,
    stats: Arc<ServeStats>,
}

/// Counters of a served environment (all slots together).
#[derive(Debug, Default)]
pub struct ServeStats {
    pub resets: AtomicU64,
    pub steps: AtomicU64,
    pub refused: AtomicU64,
    pub batches: AtomicU64,
}

impl ServedEnv {
    /// Counters of resets, steps, batches and refused requests so far.
    pub fn stats(&self) -> &ServeStats {
        &self.stats
    }
}

/// Serves `envs` (described as `what` in the log) as `name` until `shutdown` receives or its
/// sender is gone, then logs the counts.
pub fn serve_until<E>(
    bus: &Bus,
    name: &Name,
    envs: Vec<E>,
    what: &str,
    shutdown: &std::sync::mpsc::Receiver<()>,
) -> Result<(), BusError>
where
    E: Env + Send + 'static,
{
    let n = envs.len();
    let served = serve_envs(bus, name, envs)?;
    if n == 1 {
        tracing::info!(
            "serving {what} as env {name} on {}",
            bus.keys().sim_step(name)
        );
    } else {
        tracing::info!(
            "serving {n} × {what} as env {name} on {}",
            bus.keys().sim_batch(name)
        );
    }
    let _ = shutdown.recv();
    let stats = served.stats();
    tracing::info!(
        resets = stats.resets.load(Ordering::Relaxed),
        steps = stats.steps.load(Ordering::Relaxed),
        batches = stats.batches.load(Ordering::Relaxed),
        "shutting down"
    );
    Ok(())
}

/// One served environment and where its current episode is.
struct Slot<E> {
    env: E,
    /// `(episode, next t)`; `None` before the first reset and after the episode ended.
    cursor: Option<(u64, u64)>,
}

impl<E: Env> Slot<E> {
    fn reset(&mut self, seed: Option<u64>) -> Result<Observation, String> {
        let obs = self.env.reset(seed).map_err(|e| e.to_string())?;
        self.cursor = Some((obs.episode, 0));
        Ok(obs)
    }

    /// Steps if `(episode, t)` is where the episode is; the error is the refusal's reason.
    fn step(
        &mut self,
        episode: u64,
        t: u64,
        action: &crate::msg::Action,
    ) -> Result<Transition, String> {
        match self.cursor {
            None => return Err(EnvError::NotReset.to_string()),
            Some(at) if at != (episode, t) => {
                return Err(EnvError::OutOfSync(format!(
                    "request is for episode {episode} step {t}, the simulator is at episode {} \
                     step {} (is another client driving this environment?)",
                    at.0, at.1
                ))
                .to_string());
            }
            Some(_) => {}
        }
        let tr = self.env.step(action).map_err(|e| e.to_string())?;
        self.cursor = if tr.done() {
            None
        } else {
            Some((episode, t + 1))
        };
        Ok(tr)
    }
}

/// Serves `env` as `name` on `bus`: [`serve_envs`] with one slot.
pub fn serve_env<E>(bus: &Bus, name: &Name, env: E) -> Result<ServedEnv, BusError>
where
    E: Env + Send + 'static,
{
    serve_envs(bus, name, vec![env])
}

/// Serves `envs` as the slots `0..envs.len()` of environment `name` on `bus`; the spec is slot
/// 0's with `envs` set. Batches are served always; single resets and steps only with one slot.
///
/// Steps are refused (with a reason naming the mismatch) when the request's episode and step
/// index are not the slot's current ones, so two clients cannot unknowingly share a simulator.
/// No environments at all is [`BusError::Config`].
pub fn serve_envs<E>(bus: &Bus, name: &Name, envs: Vec<E>) -> Result<ServedEnv, BusError>
where
    E: Env + Send + 'static,
{
    let Some(first) = envs.first() else {
        return Err(BusError::Config(format!(
            "environment {name}: serving needs at least one environment"
        )));
    };
    let keys = bus.keys();
    let mut spec = first.spec().clone();
    spec.envs = envs.len() as u32;
    let single = envs.len() == 1;
    let stats = Arc::new(ServeStats::default());
    let slots: Vec<Slot<E>> = envs
        .into_iter()
        .map(|env| Slot { env, cursor: None })
        .collect();
    let state = Arc::new(Mutex::new(slots));

    let spec_q = bus.serve(keys.sim_spec(name), move |_req: Request<EnvSpec>| {
        Ok(spec.clone())
    })?;

    let single = if single {
        let transitions: Publisher<Transition> = bus.publisher(keys.sim_transitions(name))?;
        let (st, stats_r) = (state.clone(), stats.clone());
        let reset_q = bus.serve(keys.sim_reset(name), move |req: Request<Reset>| {
            let mut slots = st.lock().map_err(|_| poisoned())?;
            let obs = slots[0].reset(req.body.and_then(|r| r.seed))?;
            stats_r.resets.fetch_add(1, Ordering::Relaxed);
            Ok(obs)
        })?;
        let (st, stats_s) = (state.clone(), stats.clone());
        let step_q = bus.serve(keys.sim_step(name), move |req: Request<StepRequest>| {
            let refuse = |msg: String| {
                stats_s.refused.fetch_add(1, Ordering::Relaxed);
                Err(msg)
            };
            let Some(step) = req.body else {
                return refuse("step needs a StepRequest body".to_owned());
            };
            let tr = {
                let mut slots = st.lock().map_err(|_| poisoned())?;
                match slots[0].step(step.episode, step.t, &step.action) {
                    Ok(tr) => tr,
                    Err(reason) => return refuse(reason),
                }
            };
            stats_s.steps.fetch_add(1, Ordering::Relaxed);
            if let Err(e) = transitions.put(&tr) {
                tracing::warn!("cannot publish transition: {e}");
            }
            Ok(tr)
        })?;
        Some((reset_q, step_q))
    } else {
        None
    };

    let batches: Publisher<BatchReply> = bus.publisher(keys.sim_batches(name))?;
    let stats_b = stats.clone();
    let batch_q = bus.serve(keys.sim_batch(name), move |req: Request<BatchRequest>| {
        let Some(batch) = req.body else {
            stats_b.refused.fetch_add(1, Ordering::Relaxed);
            return Err("batch needs a BatchRequest body".to_owned());
        };
        let reply = {
            let mut slots = state.lock().map_err(|_| poisoned())?;
            run_batch(&mut slots, &batch)
        }
        .inspect_err(|_| {
            stats_b.refused.fetch_add(1, Ordering::Relaxed);
        })?;
        stats_b.batches.fetch_add(1, Ordering::Relaxed);
        stats_b
            .resets
            .fetch_add(reply.observations.len() as u64, Ordering::Relaxed);
        stats_b
            .steps
            .fetch_add(reply.steps.slots.len() as u64, Ordering::Relaxed);
        stats_b
            .refused
            .fetch_add(reply.refused.len() as u64, Ordering::Relaxed);
        // A batch is large: encode it for the subscribers only when there are some.
        if batches.matched()
            && let Err(e) = batches.put(&reply)
        {
            tracing::warn!("cannot publish batch: {e}");
        }
        Ok(reply)
    })?;

    Ok(ServedEnv {
        _spec: spec_q,
        _single: single,
        _batch: batch_q,
        stats,
    })
}

fn poisoned() -> String {
    "simulator state poisoned".to_owned()
}

/// Runs one batch: its resets, then its steps, in order. A malformed batch (ragged columns, a
/// slot out of range or named twice) is refused whole, before anything runs; a slot whose own
/// reset or step fails is listed in `refused` and the others go on.
fn run_batch<E: Env>(slots: &mut [Slot<E>], batch: &BatchRequest) -> Result<BatchReply, String> {
    let steps = &batch.steps;
    let rows = steps
        .rows()
        .ok_or("batch step columns (slots, episodes, ts, actions) differ in length")?;
    let mut seen = vec![false; slots.len()];
    for slot in batch
        .resets
        .iter()
        .map(|r| r.slot)
        .chain(steps.slots.iter().copied())
    {
        let seen = seen.get_mut(slot as usize).ok_or_else(|| {
            format!(
                "slot {slot} out of range: the simulator has {} slots",
                slots.len()
            )
        })?;
        if std::mem::replace(seen, true) {
            return Err(format!("slot {slot} appears twice in one batch"));
        }
    }
    let mut reply = BatchReply::default();
    for r in &batch.resets {
        match slots[r.slot as usize].reset(r.seed) {
            Ok(observation) => reply.observations.push(SlotObservation {
                slot: r.slot,
                observation,
            }),
            Err(reason) => reply.refused.push(SlotRefusal {
                slot: r.slot,
                reason,
            }),
        }
    }
    for i in 0..rows {
        let slot = steps.slots[i];
        let action = steps.actions.get(i);
        let outcome = slots[slot as usize].step(steps.episodes[i], steps.ts[i], &action);
        match outcome {
            Ok(tr) if reply.steps.push(slot, &tr) => {}
            Ok(_) => reply.refused.push(SlotRefusal {
                slot,
                reason: "the slot's transition differs in state size or action kind from the \
                         batch's first"
                    .to_owned(),
            }),
            Err(reason) => reply.refused.push(SlotRefusal { slot, reason }),
        }
    }
    Ok(reply)
}
