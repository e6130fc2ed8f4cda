//! Test hosts: network namespaces joined by veth pairs to a bridge, each a "host" with an
//! address of its own, and the faults of a real network between them — a partition (the
//! host's link down) and a slow link (latency through a delaying relay on the bridge). Needs root (as CI has); without it,
//! [`Hosts::new`] returns `None` and says why, so a test can skip with that message.

use std::process::Command;
use std::sync::atomic::{AtomicU32, Ordering};

use crate::process::{Proc, skillbus_binary};
use crate::relay::{Relay, delay_relay};

/// Hosts on one bridge; dropping it deletes the namespaces, the links and the bridge.
#[derive(Debug)]
pub struct Hosts {
    tag: String,
    subnet: u32,
    count: usize,
}

fn ip(args: &[&str]) -> Result<(), String> {
    run("ip", args)
}

fn run(program: &str, args: &[&str]) -> Result<(), String> {
    let out = Command::new(program)
        .args(args)
        .output()
        .map_err(|e| format!("{program}: {e}"))?;
    if out.status.success() {
        Ok(())
    } else {
        Err(format!(
            "{program} {}: {}",
            args.join(" "),
            String::from_utf8_lossy(&out.stderr).trim()
        ))
    }
}

impl Hosts {
    /// `count` hosts (at most 9) on a bridge of their own, host i at [`Hosts::addr`]`(i)`;
    /// `None` (after printing why) when namespaces cannot be made here.
    pub fn new(count: usize) -> Option<Hosts> {
        assert!((1..=9).contains(&count), "1 to 9 hosts");
        static N: AtomicU32 = AtomicU32::new(0);
        let n = N.fetch_add(1, Ordering::Relaxed);
        let subnet = (std::process::id() * 31 + n * 7) % 200 + 20;
        let hosts = Hosts {
            tag: format!("sb{}x{n}", std::process::id() % 100_000),
            subnet,
            count: 0,
        };
        match hosts.build(count) {
            Ok(hosts) => Some(hosts),
            Err(e) => {
                eprintln!("SKIPPED: cannot make network namespaces here ({e}); run as root");
                None
            }
        }
    }

    fn build(mut self, count: usize) -> Result<Hosts, String> {
        let bridge = self.bridge();
        ip(&["link", "add", &bridge, "type", "bridge"])?;
        self.count = 0;
        ip(&["link", "set", &bridge, "up"])?;
        let cidr = format!("{}/24", self.bridge_addr());
        ip(&["addr", "add", &cidr, "dev", &bridge])?;
        for i in 0..count {
            let (ns, outer, inner) = (self.namespace(i), self.outer(i), self.inner(i));
            ip(&["netns", "add", &ns])?;
            self.count = i + 1;
            ip(&[
                "link", "add", &outer, "type", "veth", "peer", "name", &inner,
            ])?;
            ip(&["link", "set", &inner, "netns", &ns])?;
            ip(&["link", "set", &outer, "master", &bridge])?;
            ip(&["link", "set", &outer, "up"])?;
            let cidr = format!("{}/24", self.addr(i));
            ip(&["-n", &ns, "addr", "add", &cidr, "dev", &inner])?;
            ip(&["-n", &ns, "link", "set", &inner, "up"])?;
            ip(&["-n", &ns, "link", "set", "lo", "up"])?;
        }
        Ok(self)
    }

    fn bridge(&self) -> String {
        format!("{}b", self.tag)
    }
    /// The namespace of host `i`.
    pub fn namespace(&self, i: usize) -> String {
        format!("{}h{i}", self.tag)
    }
    fn outer(&self, i: usize) -> String {
        format!("{}o{i}", self.tag)
    }
    fn inner(&self, i: usize) -> String {
        format!("{}i{i}", self.tag)
    }

    /// Host `i`'s address.
    pub fn addr(&self, i: usize) -> String {
        format!("10.213.{}.{}", self.subnet, i + 1)
    }

    /// Host `i`'s Zenoh endpoint on `port`.
    pub fn endpoint(&self, i: usize, port: u16) -> String {
        format!("tcp/{}:{port}", self.addr(i))
    }

    /// A `skillbus` process on host `i`.
    pub fn spawn(&self, i: usize, name: &str, args: &[String]) -> Proc {
        let mut cmd = Command::new("ip");
        cmd.args(["netns", "exec", &self.namespace(i)])
            .arg(skillbus_binary())
            .args(args);
        Proc::start(name, cmd, &[])
    }

    /// Cuts host `i` off the network (its link down); [`Hosts::heal`] puts it back.
    pub fn partition(&self, i: usize) {
        ip(&["link", "set", &self.outer(i), "down"]).expect("link down");
    }

    /// Reconnects host `i`.
    pub fn heal(&self, i: usize) {
        ip(&["link", "set", &self.outer(i), "up"]).expect("link up");
    }

    /// The bridge's own address (the test process reaches the hosts from it).
    pub fn bridge_addr(&self) -> String {
        format!("10.213.{}.254", self.subnet)
    }

    /// A relay on the bridge that forwards to host `i`'s `port` with `delay` each way: connect
    /// to its endpoint instead of the host's to reach the host over a slow link (the kernel
    /// here has no `netem`).
    pub fn slow_link(&self, i: usize, port: u16, delay: std::time::Duration) -> Relay {
        let target = format!("{}:{port}", self.addr(i))
            .parse()
            .expect("an address");
        let listen = format!("{}:0", self.bridge_addr())
            .parse()
            .expect("an address");
        delay_relay(listen, target, delay)
    }
}

impl Drop for Hosts {
    fn drop(&mut self) {
        for i in 0..self.count {
            let _ = ip(&["netns", "del", &self.namespace(i)]);
            let _ = ip(&["link", "del", &self.outer(i)]);
        }
        let _ = ip(&["link", "del", &self.bridge()]);
    }
}
