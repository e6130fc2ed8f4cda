//! Vector stepping: N environments of a peer process stepped in one batch per call, against the
//! same N environments stepped in this process one by one.

use std::time::{Duration, Instant};

use super::{BenchError, Harness, PeerKind, median};
use crate::env::VecEnv;
use crate::msg::{Action, BatchActions};
use crate::{Env, Name};

/// Medians over interleaved runs.
#[derive(Debug, Clone, PartialEq)]
pub struct VectorRates {
    /// Slots stepped per call.
    pub envs: usize,
    /// Environment steps per second over the bus (`VecEnv::step`, resets not counted).
    pub bus_steps_per_s: f64,
    /// The same with the slots in two halves, one stepping while the other's reply is read
    /// (`step_async`/`step_wait`, double-buffered).
    pub double_buffered_steps_per_s: f64,
    /// The same environments and actions stepped in this process: the ceiling.
    pub in_process_steps_per_s: f64,
    /// Median time of one batch call, µs.
    pub batch_us: f64,
}

impl VectorRates {
    /// The report's lines.
    pub fn lines(&self) -> Vec<String> {
        vec![
            format!(
                "  VecEnv over the bus ({} slots)   {:>10.0} env steps/s  ({:.0} µs per batch)",
                self.envs, self.bus_steps_per_s, self.batch_us
            ),
            format!(
                "  two halves, double-buffered      {:>10.0} env steps/s",
                self.double_buffered_steps_per_s
            ),
            format!(
                "  the same envs in process         {:>10.0} env steps/s  (bus = {:.0} %, double-buffered {:.0} %)",
                self.in_process_steps_per_s,
                100.0 * self.bus_steps_per_s / self.in_process_steps_per_s,
                100.0 * self.double_buffered_steps_per_s / self.in_process_steps_per_s
            ),
        ]
    }
}

/// Slot k's action at call i (the same over the bus and in process).
fn action(k: usize, i: u64) -> u32 {
    ((k as u64 * 7 + i * 3 + i / 11) % 5) as u32
}

impl Harness {
    /// `rounds` interleaved runs of `batches` calls on `envs` slots; the peer's slot k and the
    /// in-process environment k are both `make(k)`.
    pub fn vector_rates<E: Env>(
        &self,
        envs: usize,
        batches: u64,
        rounds: usize,
        make: impl Fn(u64) -> E,
    ) -> Result<VectorRates, BenchError> {
        let (mut bus, mut double, mut local, mut batch) =
            (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        for _ in 0..rounds.max(1) {
            let (rate, us) = self.vector_run(envs, batches, 1)?;
            bus.push(rate);
            batch.push(us);
            double.push(self.vector_run(envs, batches, 2)?.0);
            local.push(in_process(envs, batches, &make)?);
        }
        Ok(VectorRates {
            envs,
            bus_steps_per_s: median(bus),
            double_buffered_steps_per_s: median(double),
            in_process_steps_per_s: median(local),
            batch_us: median(batch),
        })
    }

    /// Steps `envs` slots `batches` times in `groups` slices, each slice's next batch sent as
    /// soon as its reply is read: steps per second and the median µs of a round.
    fn vector_run(
        &self,
        envs: usize,
        batches: u64,
        groups: usize,
    ) -> Result<(f64, f64), BenchError> {
        let mut child = self.spawn(PeerKind::VecEnv, "bench-vec", envs as u64)?;
        let name = Name::new("env", "bench-vec")?;
        let (wait, timeout) = (Duration::from_secs(20), Duration::from_secs(5));
        let groups = groups.clamp(1, envs);
        let mut slices = (0..groups)
            .map(|g| {
                let range = (g * envs / groups) as u32..((g + 1) * envs / groups) as u32;
                VecEnv::connect_range(&self.private.bus, &name, Some(range), wait, timeout)
            })
            .collect::<Result<Vec<_>, _>>()?;
        let actions = |slice: &VecEnv, i: u64| {
            let base = slice.slots().start as usize;
            BatchActions::Discrete((0..slice.envs()).map(|k| action(base + k, i)).collect())
        };
        for slice in &mut slices {
            let a = actions(slice, 0);
            slice.step_async(&a)?;
        }
        let warmup = (batches / 10).max(20);
        let mut samples = Vec::with_capacity(batches as usize);
        let (mut steps, mut start) = (0u64, Instant::now());
        for i in 1..=batches + warmup {
            if i == warmup {
                (steps, start) = (0, Instant::now());
            }
            let t0 = Instant::now();
            for slice in &mut slices {
                steps += slice.step_wait()?.steps.slots.len() as u64;
                let a = actions(slice, i);
                slice.step_async(&a)?;
            }
            samples.push(t0.elapsed().as_secs_f64() * 1e6);
        }
        let rate = steps as f64 / start.elapsed().as_secs_f64();
        for slice in &mut slices {
            slice.step_wait()?;
        }
        drop(child.stdin.take());
        let _ = child.wait();
        Ok((rate, median(samples.split_off(warmup as usize))))
    }
}

/// The same calls on `envs` environments in this process: steps per second.
fn in_process<E: Env>(
    envs: usize,
    batches: u64,
    make: impl Fn(u64) -> E,
) -> Result<f64, BenchError> {
    let mut all: Vec<(E, bool)> = (0..envs as u64).map(|k| (make(k), false)).collect();
    let (mut steps, start) = (0u64, Instant::now());
    for i in 0..batches {
        for (k, (env, live)) in all.iter_mut().enumerate() {
            if *live {
                let tr = env.step(&Action::Discrete(action(k, i)))?;
                *live = !tr.done();
                steps += 1;
            } else {
                env.reset(None)?;
                *live = true;
            }
        }
    }
    Ok(steps as f64 / start.elapsed().as_secs_f64())
}
