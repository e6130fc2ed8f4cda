//! `serve_env`: exposes any [`Env`] on `sim/{env}/{spec,reset,step}` and publishes every
//! transition on `sim/{env}/transitions`.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};

use super::{Env, EnvError};
use crate::BusError;
use crate::endpoints::{Publisher, Queryable, Request};
use crate::keys::Name;
use crate::msg::{EnvSpec, Observation, Reset, StepRequest, Transition};
use crate::session::Bus;

/// An environment being served. Dropping it withdraws it from the bus.
#[derive(Debug)]
pub struct ServedEnv {
    _spec: Queryable<EnvSpec, EnvSpec>,
    _reset: Queryable<Reset, Observation>,
    _step: Queryable<StepRequest, Transition>,
    stats: Arc<ServeStats>,
}

/// Counters of a served environment.
#[derive(Debug, Default)]
pub struct ServeStats {
    pub resets: AtomicU64,
    pub steps: AtomicU64,
    pub refused: AtomicU64,
}

impl ServedEnv {
    /// Counters of resets, steps and refused requests so far.
    pub fn stats(&self) -> &ServeStats {
        &self.stats
    }
}

/// Serves `env` (described as `what` in the log) as `name` until `shutdown` receives or its
/// sender is gone, then logs the counts.
pub fn serve_until<E>(
    bus: &Bus,
    name: &Name,
    env: E,
    what: &str,
    shutdown: &std::sync::mpsc::Receiver<()>,
) -> Result<(), BusError>
where
    E: Env + Send + 'static,
{
    let served = serve_env(bus, name, env)?;
    tracing::info!(
        "serving {what} as env {name} on {}",
        bus.keys().sim_step(name)
    );
    let _ = shutdown.recv();
    let stats = served.stats();
    tracing::info!(
        resets = stats.resets.load(Ordering::Relaxed),
        steps = stats.steps.load(Ordering::Relaxed),
        "shutting down"
    );
    Ok(())
}

/// The served environment and where its current episode is.
struct Served<E> {
    env: E,
    /// `(episode, next t)`; `None` before the first reset and after the episode ended.
    cursor: Option<(u64, u64)>,
}

/// Serves `env` as `name` on `bus`.
///
/// Steps are refused (with an error reply naming the mismatch) when the request's episode and
/// step index are not the current ones, so two clients cannot unknowingly share one simulator.
pub fn serve_env<E>(bus: &Bus, name: &Name, env: E) -> Result<ServedEnv, BusError>
where
    E: Env + Send + 'static,
{
    let keys = bus.keys();
    let spec = env.spec().clone();
    let stats = Arc::new(ServeStats::default());
    let state = Arc::new(Mutex::new(Served { env, cursor: None }));
    let transitions: Publisher<Transition> = bus.publisher(keys.sim_transitions(name))?;

    let spec_q = bus.serve(keys.sim_spec(name), move |_req: Request<EnvSpec>| {
        Ok(spec.clone())
    })?;

    let (st, stats_r) = (state.clone(), stats.clone());
    let reset_q = bus.serve(keys.sim_reset(name), move |req: Request<Reset>| {
        let mut served = st
            .lock()
            .map_err(|_| "simulator state poisoned".to_owned())?;
        let seed = req.body.and_then(|r| r.seed);
        let obs = served.env.reset(seed).map_err(|e| e.to_string())?;
        served.cursor = Some((obs.episode, 0));
        stats_r.resets.fetch_add(1, Ordering::Relaxed);
        Ok(obs)
    })?;

    let (st, stats_s) = (state, stats.clone());
    let step_q = bus.serve(keys.sim_step(name), move |req: Request<StepRequest>| {
        let refuse = |msg: String| {
            stats_s.refused.fetch_add(1, Ordering::Relaxed);
            Err(msg)
        };
        let Some(step) = req.body else {
            return refuse("step needs a StepRequest body".to_owned());
        };
        let tr = {
            let mut served = st.lock().map_err(|_| "simulator state poisoned".to_owned())?;
            match served.cursor {
                None => return refuse(EnvError::NotReset.to_string()),
                Some((episode, t)) if (episode, t) != (step.episode, step.t) => {
                    return refuse(
                        EnvError::OutOfSync(format!(
                            "request is for episode {} step {}, the simulator is at episode {episode} step {t} \
                             (is another client driving this environment?)",
                            step.episode, step.t
                        ))
                        .to_string(),
                    );
                }
                Some(_) => {}
            }
            let tr = match served.env.step(&step.action) {
                Ok(tr) => tr,
                Err(e) => return refuse(e.to_string()),
            };
            served.cursor = if tr.done() { None } else { Some((step.episode, step.t + 1)) };
            tr
        };
        stats_s.steps.fetch_add(1, Ordering::Relaxed);
        if let Err(e) = transitions.put(&tr) {
            tracing::warn!("cannot publish transition: {e}");
        }
        Ok(tr)
    })?;

    Ok(ServedEnv {
        _spec: spec_q,
        _reset: reset_q,
        _step: step_q,
        stats,
    })
}
