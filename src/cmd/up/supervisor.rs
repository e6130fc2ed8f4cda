//! The supervisor loop of `skillbus up`: one event channel for exits, restarts and signals.

use std::io::{BufRead, BufReader, Write};
use std::os::unix::process::CommandExt;
use std::path::PathBuf;
use std::process::{Child, Command, ExitCode, ExitStatus, Stdio};
use std::sync::mpsc::{self, RecvTimeoutError, Sender};
use std::time::{Duration, Instant};

use anyhow::{Context, Result};
use nix::sys::signal::{Signal, kill};
use nix::unistd::Pid;

use super::manifest::{Kind, Process, Restart};
use crate::cmd::BusArgs;

/// A run shorter than this counts as a quick failure for the restart limit.
const STABLE_RUN: Duration = Duration::from_secs(30);
const BACKOFF_START: Duration = Duration::from_millis(500);
const BACKOFF_MAX: Duration = Duration::from_secs(30);
/// How long a child gets to stop after SIGTERM before SIGKILL.
const STOP_GRACE: Duration = Duration::from_secs(5);

enum Event {
    Exited {
        idx: usize,
        generation: u32,
        status: std::io::Result<ExitStatus>,
    },
    Restart {
        idx: usize,
    },
    Signal,
}

#[derive(Debug, PartialEq, Eq)]
enum State {
    Running { pid: u32, since: Instant },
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

pub struct Supervisor {
    bus: BusArgs,
    slots: Vec<Slot>,
    dir: PathBuf,
    tx: Sender<Event>,
    rx: mpsc::Receiver<Event>,
    width: usize,
}

impl Supervisor {
    pub fn new(bus: BusArgs, procs: Vec<Process>, dir: PathBuf) -> Supervisor {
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
            bus,
            slots,
            dir,
            tx,
            rx,
            width,
        }
    }

    pub fn run(mut self) -> Result<ExitCode> {
        let signals = crate::signal::shutdown_channel()?;
        let tx = self.tx.clone();
        std::thread::spawn(move || {
            while signals.recv().is_ok() {
                if tx.send(Event::Signal).is_err() {
                    break;
                }
            }
        });
        // `up` holds a session of its own: on a fresh machine it takes the well-known port, so
        // the children mesh through it and stay meshed when any of them restarts.
        let (bus, _presence) = self.bus.open_as("up")?;
        for idx in 0..self.slots.len() {
            self.start(idx)?;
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
        drop(bus);
        Ok(if failed {
            ExitCode::FAILURE
        } else {
            ExitCode::SUCCESS
        })
    }

    /// Handles an exit; returns false when the process gave up and `up` must stop.
    fn exited(&mut self, idx: usize, status: std::io::Result<ExitStatus>) -> bool {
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
        let delay = BACKOFF_START
            .saturating_mul(1 << (slot.quick_failures - 1).min(16))
            .min(BACKOFF_MAX);
        tracing::warn!("{} exited ({how}); restarting in {delay:?}", slot.proc.name);
        slot.state = State::Waiting;
        let tx = self.tx.clone();
        std::thread::spawn(move || {
            std::thread::sleep(delay);
            let _ = tx.send(Event::Restart { idx });
        });
        true
    }

    fn start(&mut self, idx: usize) -> Result<()> {
        let exe = std::env::current_exe().context("locating the skillbus executable")?;
        let slot = &mut self.slots[idx];
        let mut cmd = Command::new(exe);
        cmd.args(self.bus.to_flags())
            .args(["--instance", &slot.proc.name])
            .args(&slot.proc.run)
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            // Own process group: Ctrl-C reaches `up` only, which stops the children in order.
            .process_group(0);
        if !self.dir.as_os_str().is_empty() {
            cmd.current_dir(&self.dir);
        }
        let mut child: Child = cmd
            .spawn()
            .with_context(|| format!("starting {}", slot.proc.name))?;
        slot.generation += 1;
        let name = format!("{:>w$}", slot.proc.name, w = self.width);
        if let Some(out) = child.stdout.take() {
            prefix_lines(out, name.clone(), false);
        }
        if let Some(err) = child.stderr.take() {
            prefix_lines(err, name, true);
        }
        tracing::info!(
            "started {} (pid {}): {}",
            slot.proc.name,
            child.id(),
            slot.proc.run.join(" ")
        );
        slot.state = State::Running {
            pid: child.id(),
            since: Instant::now(),
        };
        let (tx, generation) = (self.tx.clone(), slot.generation);
        std::thread::spawn(move || {
            let status = child.wait();
            let _ = tx.send(Event::Exited {
                idx,
                generation,
                status,
            });
        });
        Ok(())
    }

    /// Stops running children in reverse start order: SIGTERM, then SIGKILL after the grace period.
    fn stop_all(&mut self) {
        for idx in (0..self.slots.len()).rev() {
            let State::Running { pid, .. } = self.slots[idx].state else {
                self.slots[idx].state = State::Done;
                continue;
            };
            let name = self.slots[idx].proc.name.clone();
            let pid = Pid::from_raw(pid as i32);
            let _ = kill(pid, Signal::SIGTERM);
            let deadline = Instant::now() + STOP_GRACE;
            let mut killed = false;
            loop {
                let left = deadline.saturating_duration_since(Instant::now());
                match self.rx.recv_timeout(if killed { STOP_GRACE } else { left }) {
                    Ok(Event::Exited {
                        idx: i, generation, ..
                    }) if i == idx && generation == self.slots[idx].generation => {
                        tracing::info!("stopped {name}");
                        break;
                    }
                    Ok(Event::Signal) | Err(RecvTimeoutError::Timeout) if !killed => {
                        tracing::warn!("{name} did not stop; killing it");
                        let _ = kill(pid, Signal::SIGKILL);
                        killed = true;
                    }
                    Ok(_) => {}
                    Err(_) => break,
                }
            }
            self.slots[idx].state = State::Done;
        }
    }
}

/// Copies a child's output line by line, prefixed with its name.
fn prefix_lines(pipe: impl std::io::Read + Send + 'static, name: String, stderr: bool) {
    std::thread::spawn(move || {
        for line in BufReader::new(pipe).lines() {
            let Ok(line) = line else { break };
            if stderr {
                let _ = writeln!(std::io::stderr().lock(), "{name} | {line}");
            } else {
                let _ = writeln!(std::io::stdout().lock(), "{name} | {line}");
            }
        }
    });
}
