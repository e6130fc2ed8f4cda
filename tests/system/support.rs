//! Support for the system tests: real `skillbus` processes on loopback with ephemeral ports,
//! a hub session per test, timeouts on every wait, and teardown that kills what is left.

use std::io::{BufRead, BufReader};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::mpsc::{self, Receiver};
use std::time::{Duration, Instant};

use skillbus_bus::{Bus, BusConfig, Name};

/// Default timeout of every wait in the system tests.
pub const WAIT: Duration = Duration::from_secs(20);

/// A namespace no other test (or process on this machine) uses.
pub fn unique_namespace(test: &str) -> String {
    static N: AtomicU32 = AtomicU32::new(0);
    format!(
        "test-{test}-{}-{}",
        std::process::id(),
        N.fetch_add(1, Ordering::Relaxed)
    )
}

/// A free loopback TCP port (bound, read, released).
pub fn free_port() -> u16 {
    let l = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    l.local_addr().unwrap().port()
}

/// A test's own session, listening on an ephemeral loopback port: the processes of the test
/// connect to it and mesh through it.
pub struct Hub {
    pub bus: Bus,
    pub ns: String,
    pub locator: String,
}

impl Hub {
    pub fn new(test: &str) -> Hub {
        let ns = unique_namespace(test);
        let bus = Bus::open(&BusConfig {
            namespace: Name::new("namespace", ns.clone()).unwrap(),
            listen: vec!["tcp/127.0.0.1:0".into()],
            ..BusConfig::default()
        })
        .unwrap();
        let locator = bus
            .locators()
            .into_iter()
            .next()
            .expect("hub has a locator");
        Hub { bus, ns, locator }
    }

    /// `skillbus` flags that join this hub.
    pub fn flags(&self) -> Vec<String> {
        vec![
            "--namespace".into(),
            self.ns.clone(),
            "--connect".into(),
            self.locator.clone(),
            "--listen".into(),
            "tcp/127.0.0.1:0".into(),
        ]
    }

    /// Starts `skillbus <hub flags> <args>`.
    pub fn spawn(&self, name: &str, args: &[&str]) -> Proc {
        let mut all: Vec<String> = self.flags();
        all.extend(args.iter().map(|s| s.to_string()));
        Proc::spawn(name, &all, &[])
    }
}

/// A child `skillbus` process whose output lines are collected; killed on drop.
pub struct Proc {
    pub name: String,
    child: Child,
    lines: Receiver<String>,
    pub seen: Vec<String>,
}

impl Proc {
    pub fn spawn(name: &str, args: &[String], env: &[(&str, &str)]) -> Proc {
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_skillbus"));
        cmd.args(args)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped());
        cmd.env("RUST_LOG", "info");
        for (k, v) in env {
            cmd.env(k, v);
        }
        let mut child = cmd.spawn().expect("spawn skillbus");
        let (tx, lines) = mpsc::channel();
        for pipe in [
            child
                .stdout
                .take()
                .map(|p| Box::new(p) as Box<dyn std::io::Read + Send>),
            child
                .stderr
                .take()
                .map(|p| Box::new(p) as Box<dyn std::io::Read + Send>),
        ]
        .into_iter()
        .flatten()
        {
            let tx = tx.clone();
            let tag = name.to_owned();
            std::thread::spawn(move || {
                for line in BufReader::new(pipe).lines().map_while(Result::ok) {
                    eprintln!("[{tag}] {line}");
                    if tx.send(line).is_err() {
                        break;
                    }
                }
            });
        }
        Proc {
            name: name.to_owned(),
            child,
            lines,
            seen: Vec::new(),
        }
    }

    /// Waits for an output line containing `needle`; panics with what was seen after `timeout`.
    pub fn wait_for_line(&mut self, needle: &str, timeout: Duration) -> String {
        let deadline = Instant::now() + timeout;
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            match self.lines.recv_timeout(left) {
                Ok(line) => {
                    self.seen.push(line.clone());
                    if line.contains(needle) {
                        return line;
                    }
                }
                Err(_) => panic!(
                    "{}: no line containing {needle:?} within {timeout:?}; saw:\n{}",
                    self.name,
                    self.seen.join("\n")
                ),
            }
        }
    }

    /// Waits for the process to exit, reading its output; panics after `timeout`.
    pub fn wait_exit(&mut self, timeout: Duration) -> ExitStatus {
        let deadline = Instant::now() + timeout;
        loop {
            if let Some(status) = self.child.try_wait().unwrap() {
                while let Ok(line) = self.lines.recv_timeout(Duration::from_millis(200)) {
                    self.seen.push(line);
                }
                return status;
            }
            match self.lines.recv_timeout(Duration::from_millis(20)) {
                Ok(line) => self.seen.push(line),
                Err(_) if Instant::now() > deadline => {
                    panic!(
                        "{} did not exit within {timeout:?}; saw:\n{}",
                        self.name,
                        self.seen.join("\n")
                    )
                }
                Err(_) => {}
            }
        }
    }

    pub fn pid(&self) -> u32 {
        self.child.id()
    }

    /// SIGKILL: the process gets no chance to clean up.
    pub fn kill9(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }

    /// SIGTERM, as a supervisor or Ctrl-C would send.
    pub fn term(&self) {
        let _ = nix::sys::signal::kill(
            nix::unistd::Pid::from_raw(self.child.id() as i32),
            nix::sys::signal::Signal::SIGTERM,
        );
    }
}

impl Drop for Proc {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Polls `f` until it returns `Some`, or panics after `timeout` with `what`.
pub fn eventually<T>(what: &str, timeout: Duration, mut f: impl FnMut() -> Option<T>) -> T {
    let deadline = Instant::now() + timeout;
    loop {
        if let Some(v) = f() {
            return v;
        }
        if Instant::now() > deadline {
            panic!("timed out after {timeout:?} waiting for {what}");
        }
        std::thread::sleep(Duration::from_millis(25));
    }
}
