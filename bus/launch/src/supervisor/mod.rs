//! The supervisor loop of `skillbus up`: one event channel for exits, restarts and signals.

mod child;
mod restart;

use std::path::PathBuf;
use std::sync::mpsc::{self, Receiver, Sender};
use std::time::{Duration, Instant};

use crate::error::SupervisorError;
use crate::manifest::{Kind, Process, Restart};
use restart::{STABLE_RUN, backoff};

/// How a supervised run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    /// Stopped by a signal, or every job finished successfully.
    Success,
    /// A process gave up restarting, or a job failed.
    Failure,
}

enum Event {
    Exited {
        idx: usize,
        generation: u32,
        status: std::io::Result<std::process::ExitStatus>,
    },
    Restart {
        idx: usize,
    },
    Signal,
}

#[derive(Debug, PartialEq, Eq)]
enum State {
    Running {
        pid: u32,
        since: Instant,
    },
    /// Not started yet: a job it runs `after` has not finished.
    Pending,
    Waiting,
    Done,
    Failed,
}

struct Slot {
    proc: Process,
    state: State,
    generation: u32,
    quick_failures: u32,
}

/// Runs processes as children of this one: each is `program`, then `base_args` (the bus flags),
/// then `--instance NAME`, then the process's `run`.
pub struct Supervisor {
    program: PathBuf,
    base_args: Vec<String>,
    slots: Vec<Slot>,
    dir: PathBuf,
    tx: Sender<Event>,
    rx: Receiver<Event>,
    width: usize,
}

impl std::fmt::Debug for Supervisor {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Supervisor")
            .field("program", &self.program)
            .field("processes", &self.slots.len())
            .finish_non_exhaustive()
    }
}

impl Supervisor {
    /// `dir` is the children's working directory (empty: this process's).
    pub fn new(
        program: PathBuf,
        base_args: Vec<String>,
        procs: Vec<Process>,
        dir: PathBuf,
    ) -> Supervisor {
        let (tx, rx) = mpsc::channel();
        let width = procs.iter().map(|p| p.name.len()).max().unwrap_or(0);
        let slots = procs
            .into_iter()
            .map(|proc| Slot {
                proc,
                state: State::Waiting,
                generation: 0,
                quick_failures: 0,
            })
            .collect();
        Supervisor {
            program,
            base_args,
            slots,
            dir,
            tx,
            rx,
            width,
        }
    }

    /// Starts every process and supervises them until `shutdown` receives (one `()` per
    /// signal), a process gives up, or every job has finished; then stops them all.
    pub fn run(mut self, shutdown: Receiver<()>) -> Result<Outcome, SupervisorError> {
        let tx = self.tx.clone();
        std::thread::spawn(move || {
            while shutdown.recv().is_ok() {
                if tx.send(Event::Signal).is_err() {
                    break;
                }
            }
        });
        for idx in 0..self.slots.len() {
            if self.slots[idx].proc.after.is_empty() {
                self.start(idx)?;
            } else {
                self.slots[idx].state = State::Pending;
            }
        }
        let has_jobs = self.slots.iter().any(|s| s.proc.kind == Kind::Job);
        let mut failed = false;
        while let Ok(event) = self.rx.recv() {
            match event {
                Event::Signal => {
                    tracing::info!("stopping (signal)");
                    break;
                }
                Event::Restart { idx } => {
                    if self.slots[idx].state == State::Waiting {
                        self.start(idx)?;
                    }
                }
                Event::Exited {
                    idx,
                    generation,
                    status,
                } => {
                    if generation != self.slots[idx].generation {
                        continue;
                    }
                    if !self.exited(idx, status) {
                        failed = true;
                        break;
                    }
                    self.start_ready()?;
                    let jobs_done = self
                        .slots
                        .iter()
                        .filter(|s| s.proc.kind == Kind::Job)
                        .all(|s| matches!(s.state, State::Done | State::Failed));
                    if has_jobs && jobs_done {
                        tracing::info!("all jobs finished");
                        failed = self.slots.iter().any(|s| s.state == State::Failed);
                        break;
                    }
                }
            }
        }
        self.stop_all();
        Ok(if failed {
            Outcome::Failure
        } else {
            Outcome::Success
        })
    }

    /// Starts the pending processes whose `after` jobs have all finished; those with a failed
    /// one never start (and count as failed).
    fn start_ready(&mut self) -> Result<(), SupervisorError> {
        loop {
            let state_of = |name: &str| {
                self.slots
                    .iter()
                    .find(|s| s.proc.name == name)
                    .map(|s| &s.state)
            };
            let next = self.slots.iter().position(|s| {
                s.state == State::Pending
                    && s.proc
                        .after
                        .iter()
                        .all(|d| matches!(state_of(d), Some(State::Done | State::Failed) | None))
            });
            let Some(idx) = next else {
                return Ok(());
            };
            let failed_dep = self.slots[idx]
                .proc
                .after
                .iter()
                .find(|d| matches!(state_of(d), Some(State::Failed)))
                .cloned();
            match failed_dep {
                Some(dep) => {
                    tracing::error!("{} not started: {dep} failed", self.slots[idx].proc.name);
                    self.slots[idx].state = State::Failed;
                }
                None => self.start(idx)?,
            }
        }
    }

    /// Handles an exit; returns false when the process gave up and `up` must stop.
    fn exited(&mut self, idx: usize, status: std::io::Result<std::process::ExitStatus>) -> bool {
        let slot = &mut self.slots[idx];
        let ran = match slot.state {
            State::Running { since, .. } => since.elapsed(),
            _ => Duration::ZERO,
        };
        let ok = status.as_ref().is_ok_and(|s| s.success());
        let how = match &status {
            Ok(s) => s.to_string(),
            Err(e) => format!("wait failed: {e}"),
        };
        let restart = match slot.proc.restart_policy() {
            Restart::Always => true,
            Restart::OnFailure => !ok,
            Restart::Never => false,
        };
        if !restart {
            tracing::info!("{} exited ({how})", slot.proc.name);
            slot.state = if ok || slot.proc.kind == Kind::Service {
                State::Done
            } else {
                State::Failed
            };
            return true;
        }
        slot.quick_failures = if ran < STABLE_RUN {
            slot.quick_failures + 1
        } else {
            1
        };
        if slot.quick_failures > slot.proc.max_restarts {
            tracing::error!(
                "{} exited ({how}) {} times in a row within {STABLE_RUN:?}; giving up",
                slot.proc.name,
                slot.quick_failures
            );
            slot.state = State::Failed;
            return false;
        }
        let delay = backoff(slot.quick_failures);
        tracing::warn!("{} exited ({how}); restarting in {delay:?}", slot.proc.name);
        slot.state = State::Waiting;
        let tx = self.tx.clone();
        std::thread::spawn(move || {
            std::thread::sleep(delay);
            let _ = tx.send(Event::Restart { idx });
        });
        true
    }
}
