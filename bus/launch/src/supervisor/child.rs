//! Starting a supervised child (its output prefixed with its name) and stopping them all.

use std::io::{BufRead, BufReader, Write};
use std::os::unix::process::CommandExt;
use std::process::{Child, Command, Stdio};
use std::sync::mpsc::RecvTimeoutError;
use std::time::{Duration, Instant};

use nix::sys::signal::{Signal, kill};
use nix::unistd::Pid;

use super::{Event, State, Supervisor};
use crate::error::SupervisorError;

/// How long a child gets to stop after SIGTERM before SIGKILL.
const STOP_GRACE: Duration = Duration::from_secs(5);

impl Supervisor {
    pub(super) fn start(&mut self, idx: usize) -> Result<(), SupervisorError> {
        let slot = &mut self.slots[idx];
        let mut cmd = Command::new(&self.program);
        cmd.args(&self.base_args)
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
        let mut child: Child = cmd.spawn().map_err(|source| SupervisorError::Spawn {
            name: slot.proc.name.clone(),
            source,
        })?;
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
    pub(super) fn stop_all(&mut self) {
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
