//! Real `skillbus` processes on loopback: a hub session per test that the processes join on an
//! ephemeral port, output lines collected, timeouts on every wait, and teardown that kills what
//! is left.

use std::io::{BufRead, BufReader};
use std::path::PathBuf;
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::mpsc::{self, Receiver};
use std::time::{Duration, Instant};

use skillbus_bus::Bus;
use skillbus_bus::private::PrivateBus;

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

/// A loopback TCP port for a test's own well-known rendezvous (`SKILLBUS_WELL_KNOWN`), which
/// every process of the test must know in advance, so it cannot be `:0`. It is taken below
/// Linux's ephemeral range (32768–60999), where no `:0` bind of this or another process can
/// land on it between this check and the process binding it; candidates are spread by process
/// id and a counter so that concurrent tests do not try the same ones.
pub fn well_known_port() -> u16 {
    static N: AtomicU32 = AtomicU32::new(0);
    let start = (std::process::id() * 7919 + N.fetch_add(1, Ordering::Relaxed) * 104_729) % 12_000;
    (0..12_000u32)
        .map(|k| 20_000 + ((start + k * 37) % 12_000) as u16)
        .find(|&port| std::net::TcpListener::bind(("127.0.0.1", port)).is_ok())
        .expect("a free loopback port in 20000-31999")
}

/// The `skillbus` binary of this build: `SKILLBUS_BIN`, or `skillbus` in the target directory
/// the running test binary was built into (`target/<profile>/deps/<test>` → `target/<profile>/`).
pub fn skillbus_binary() -> PathBuf {
    if let Some(p) = std::env::var_os("SKILLBUS_BIN") {
        return PathBuf::from(p);
    }
    let exe = std::env::current_exe().expect("the test binary's path");
    let mut dir = exe.parent().expect("a folder").to_path_buf();
    if dir.ends_with("deps") {
        dir.pop();
    }
    dir.join(format!("skillbus{}", std::env::consts::EXE_SUFFIX))
}

/// A test's own session, listening on an ephemeral loopback port: the processes of the test
/// connect to it and mesh through it.
#[derive(Debug)]
pub struct Hub {
    pub bus: Bus,
    pub ns: String,
    pub locator: String,
}

impl Hub {
    pub fn new(test: &str) -> Hub {
        let PrivateBus {
            bus,
            namespace,
            locator,
            ..
        } = PrivateBus::open(&unique_namespace(test)).expect("the hub's session opens");
        Hub {
            bus,
            ns: namespace,
            locator,
        }
    }

    /// `skillbus` flags that join this hub.
    pub fn flags(&self) -> Vec<String> {
        PrivateBus::flags_joining(&self.ns, &self.locator).to_vec()
    }

    /// Starts `skillbus <hub flags> <args>`.
    pub fn spawn(&self, name: &str, args: &[&str]) -> Proc {
        let mut all: Vec<String> = self.flags();
        all.extend(args.iter().map(|s| s.to_string()));
        Proc::spawn(name, &all, &[])
    }
}

/// A child `skillbus` process whose output lines are collected; killed on drop.
#[derive(Debug)]
pub struct Proc {
    pub name: String,
    child: Child,
    lines: Receiver<String>,
    pub seen: Vec<String>,
}

impl Proc {
    pub fn spawn(name: &str, args: &[String], env: &[(&str, &str)]) -> Proc {
        let mut cmd = Command::new(skillbus_binary());
        cmd.args(args);
        Proc::start(name, cmd, env)
    }

    /// Starts `cmd` (a `skillbus` command line, perhaps behind a wrapper such as
    /// `ip netns exec`), its output collected as [`Proc::spawn`]'s is.
    pub fn start(name: &str, mut cmd: Command, env: &[(&str, &str)]) -> Proc {
        cmd.stdin(Stdio::piped())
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
