//! `skillbus bench bus`: bus throughput and round trip against raw Zenoh, between two processes,
//! measured in the same run.

use std::io::Read;
use std::process::{Command, Stdio};
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

use anyhow::{Context, Result, bail};
use clap::{Args, Subcommand, ValueEnum};
use skillbus_bus::endpoints::Update;
use skillbus_bus::env::{RemoteEnv, serve_env};
use skillbus_bus::msg::{Action, Transition};
use skillbus_bus::{Bus, Env, Name, codec};
use skillbus_sim::pinball::{Pinball, PinballConfig, PinballOptions};
use zenoh::Wait;
use zenoh::qos::CongestionControl;

use super::BusArgs;

#[derive(Debug, Subcommand)]
pub enum BenchCommand {
    /// Throughput of Transition messages and RemoteEnv round trip vs raw Zenoh (spawns a peer).
    Bus(BusBenchArgs),
    /// The peer side of `bench bus` (started by it).
    #[command(hide = true)]
    Peer(PeerArgs),
}

#[derive(Debug, Args)]
pub struct BusBenchArgs {
    /// Messages per throughput run.
    #[arg(long, default_value_t = 1_000_000)]
    pub messages: u64,
    /// Round trips per latency run.
    #[arg(long, default_value_t = 5_000)]
    pub round_trips: u64,
    /// Interleaved repetitions of every measurement; medians are reported.
    #[arg(long, default_value_t = 5)]
    pub rounds: usize,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum PeerKind {
    /// Publish 8-byte raw payloads.
    Raw8,
    /// Publish raw payloads as long as an encoded Transition.
    RawEqual,
    /// Publish typed Transitions.
    Typed,
    /// Serve a raw queryable answering 8 bytes.
    RawQueryable,
    /// Serve Pinball with serve_env.
    Env,
}

#[derive(Debug, Args)]
pub struct PeerArgs {
    #[arg(long, value_enum)]
    pub kind: PeerKind,
    #[arg(long)]
    pub key: String,
    #[arg(long, default_value_t = 0)]
    pub count: u64,
}

pub fn run(bus: &BusArgs, cmd: BenchCommand) -> Result<()> {
    match cmd {
        BenchCommand::Bus(a) => bench_bus(bus, a),
        BenchCommand::Peer(a) => peer(bus, a),
    }
}

/// Opens the parent's private bus (ephemeral loopback port) and spawns a peer connected to it.
struct Harness {
    bus: Bus,
    ns: String,
    locator: String,
}

impl Harness {
    fn open() -> Result<Harness> {
        let ns = format!("bench-{}", std::process::id());
        let args = BusArgs {
            namespace: ns.clone(),
            connect: vec![],
            listen: vec!["tcp/127.0.0.1:0".to_owned()],
            zenoh_config: None,
            well_known: skillbus_bus::session::WELL_KNOWN_ENDPOINT.to_owned(),
            instance: None,
        };
        let bus = args.open()?;
        let locator = bus
            .locators()
            .into_iter()
            .next()
            .context("the bench session has no locator")?;
        Ok(Harness { bus, ns, locator })
    }

    fn spawn(&self, kind: PeerKind, key: &str, count: u64) -> Result<std::process::Child> {
        let exe = std::env::current_exe()?;
        Command::new(exe)
            .args([
                "--namespace",
                &self.ns,
                "--connect",
                &self.locator,
                "--listen",
                "tcp/127.0.0.1:0",
            ])
            .args([
                "bench",
                "peer",
                "--kind",
                kind.to_possible_value()
                    .map(|v| v.get_name().to_owned())
                    .unwrap_or_default()
                    .as_str(),
            ])
            .args(["--key", key, "--count", &count.to_string()])
            .stdin(Stdio::piped())
            .spawn()
            .context("spawning the bench peer")
    }
}

fn bench_bus(_bus: &BusArgs, a: BusBenchArgs) -> Result<()> {
    let h = Harness::open()?;
    let eq = codec::encode(&Transition::example())?.len();
    let rounds = a.rounds.max(1);
    println!(
        "bus throughput: {} messages per run, {rounds} interleaved runs each, publisher and subscriber \
         in two processes (loopback TCP); medians",
        a.messages
    );
    let (mut raw8, mut raw_eq, mut typed) = (Vec::new(), Vec::new(), Vec::new());
    for _ in 0..rounds {
        raw8.push(throughput(&h, PeerKind::Raw8, a.messages)?);
        raw_eq.push(throughput(&h, PeerKind::RawEqual, a.messages)?);
        typed.push(throughput(&h, PeerKind::Typed, a.messages)?);
    }
    let (raw8, raw_eq, typed) = (median(raw8), median(raw_eq), median(typed));
    println!("  raw zenoh, 8-byte payload         {raw8:>10.0} msg/s");
    println!("  raw zenoh, {eq}-byte payload       {raw_eq:>10.0} msg/s");
    println!(
        "  skillbus Transition ({eq} bytes)   {typed:>10.0} msg/s  = {:.0} % of raw same size, {:.0} % of raw 8-byte",
        100.0 * typed / raw_eq,
        100.0 * typed / raw8
    );
    println!(
        "round trip: {} queries per run, {rounds} interleaved runs each; medians",
        a.round_trips
    );
    let (mut raw, mut env) = (Vec::new(), Vec::new());
    for _ in 0..rounds {
        raw.push(round_trip(&h, PeerKind::RawQueryable, a.round_trips)?);
        env.push(round_trip(&h, PeerKind::Env, a.round_trips)?);
    }
    let (raw, env) = (median(raw), median(env));
    println!("  raw zenoh query (8-byte reply)   {raw:>7.1} µs");
    println!(
        "  RemoteEnv step (Pinball)         {env:>7.1} µs  = {:.2}× raw",
        env / raw
    );
    Ok(())
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Subscribes, starts a publishing peer, and returns received messages per second.
fn throughput(h: &Harness, kind: PeerKind, n: u64) -> Result<f64> {
    let key = format!("skillbus/{}/bench/{kind:?}", h.ns);
    // Arrival times as nanoseconds since `base`, in atomics: the counting itself must cost
    // next to nothing, or it would hide the difference being measured.
    let base = Instant::now();
    let count = Arc::new(AtomicU64::new(0));
    let first = Arc::new(AtomicU64::new(0));
    let last = Arc::new(AtomicU64::new(0));
    let on_msg = {
        let (count, first, last) = (count.clone(), first.clone(), last.clone());
        move || {
            let now = base.elapsed().as_nanos() as u64;
            if count.fetch_add(1, Ordering::Relaxed) == 0 {
                first.store(now, Ordering::Relaxed);
            }
            last.store(now, Ordering::Relaxed);
        }
    };
    let _raw_sub;
    let _typed_sub;
    if kind == PeerKind::Typed {
        _typed_sub = Some(h.bus.subscribe::<Transition, _>(key.clone(), move |u| {
            if let Update::Put { value, .. } = u {
                std::hint::black_box(value);
                on_msg();
            }
        })?);
    } else {
        _raw_sub = Some(
            h.bus
                .session()
                .declare_subscriber(key.clone())
                .callback(move |s| {
                    std::hint::black_box(s.payload().len());
                    on_msg();
                })
                .wait()
                .map_err(|e| anyhow::anyhow!("{e}"))?,
        );
    }
    let mut child = h.spawn(kind, &key, n)?;
    let deadline = Instant::now() + Duration::from_secs(120);
    let mut idle_since = Instant::now();
    let mut seen = 0;
    while count.load(Ordering::Relaxed) < n && Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(20));
        let c = count.load(Ordering::Relaxed);
        if c != seen {
            seen = c;
            idle_since = Instant::now();
        } else if c > 0 && idle_since.elapsed() > Duration::from_secs(2) {
            break;
        }
    }
    let _ = child.wait();
    let received = count.load(Ordering::Relaxed);
    if received < 2 {
        bail!("no messages received for {kind:?}");
    }
    if received < n {
        println!("  ({kind:?}: received {received} of {n})");
    }
    let span = (last.load(Ordering::Relaxed) - first.load(Ordering::Relaxed)) as f64 * 1e-9;
    Ok((received - 1) as f64 / span.max(1e-9))
}

/// Starts a serving peer and measures `n` round trips: the median, in µs.
fn round_trip(h: &Harness, kind: PeerKind, n: u64) -> Result<f64> {
    let key = format!("skillbus/{}/bench/{kind:?}", h.ns);
    let mut child = h.spawn(kind, &key, 0)?;
    let mut samples = Vec::with_capacity(n as usize);
    let warmup = (n / 10).max(100);
    if kind == PeerKind::Env {
        let name = Name::new("env", "bench")?;
        let mut env = RemoteEnv::connect(
            &h.bus,
            &name,
            Duration::from_secs(20),
            Duration::from_secs(5),
        )?;
        env.reset(Some(1))?;
        for i in 0..n + warmup {
            let start = Instant::now();
            let tr = env.step(&Action::Discrete((i % 5) as u32))?;
            let dt = start.elapsed();
            if tr.done() {
                env.reset(Some(i))?;
            }
            if i >= warmup {
                samples.push(dt);
            }
        }
    } else {
        let querier = h
            .bus
            .session()
            .declare_querier(key.clone())
            .timeout(Duration::from_secs(5))
            .wait()
            .map_err(|e| anyhow::anyhow!("{e}"))?;
        // Wait for the peer's queryable.
        let deadline = Instant::now() + Duration::from_secs(20);
        while !querier
            .matching_status()
            .wait()
            .map_err(|e| anyhow::anyhow!("{e}"))?
            .matching()
        {
            if Instant::now() > deadline {
                bail!("bench peer did not appear");
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        for i in 0..n + warmup {
            let start = Instant::now();
            let replies = querier.get().wait().map_err(|e| anyhow::anyhow!("{e}"))?;
            let reply = replies
                .recv()
                .map_err(|e| anyhow::anyhow!("no reply: {e}"))?;
            std::hint::black_box(reply);
            let dt = start.elapsed();
            if i >= warmup {
                samples.push(dt);
            }
        }
    }
    drop(child.stdin.take());
    let _ = child.wait();
    Ok(median(
        samples.iter().map(|d| d.as_secs_f64() * 1e6).collect(),
    ))
}

/// The peer process: publishes `count` messages, or serves until its stdin closes.
fn peer(bus_args: &BusArgs, a: PeerArgs) -> Result<()> {
    let bus = bus_args.open()?;
    let session = bus.session();
    match a.kind {
        PeerKind::Raw8 | PeerKind::RawEqual | PeerKind::Typed => {
            let tr = Transition::example();
            let len = if a.kind == PeerKind::Raw8 {
                8
            } else {
                codec::encode(&tr)?.len()
            };
            let raw = session
                .declare_publisher(a.key.clone())
                .congestion_control(CongestionControl::Block)
                .wait()
                .map_err(|e| anyhow::anyhow!("{e}"))?;
            let typed = bus.publisher::<Transition>(a.key.clone())?;
            let deadline = Instant::now() + Duration::from_secs(20);
            while !raw
                .matching_status()
                .wait()
                .map_err(|e| anyhow::anyhow!("{e}"))?
                .matching()
            {
                if Instant::now() > deadline {
                    bail!("no subscriber appeared on {}", a.key);
                }
                std::thread::sleep(Duration::from_millis(10));
            }
            let payload = vec![7u8; len];
            let mut t = tr;
            for i in 0..a.count {
                if a.kind == PeerKind::Typed {
                    t.t = i;
                    typed.put(&t)?;
                } else {
                    raw.put(payload.clone())
                        .wait()
                        .map_err(|e| anyhow::anyhow!("{e}"))?;
                }
            }
            // Let the last batch leave before the session closes.
            bus.close()?;
        }
        PeerKind::RawQueryable => {
            let _q = session
                .declare_queryable(a.key.clone())
                .callback(|q| {
                    let _ = q.reply(q.key_expr().clone(), vec![0u8; 8]).wait();
                })
                .wait()
                .map_err(|e| anyhow::anyhow!("{e}"))?;
            let _ = std::io::stdin().read_to_end(&mut Vec::new());
        }
        PeerKind::Env => {
            let config = PinballConfig::resolve("simple")?;
            let env = Pinball::new(config, PinballOptions::default());
            let _served = serve_env(&bus, &Name::new("env", "bench")?, env)?;
            let _ = std::io::stdin().read_to_end(&mut Vec::new());
        }
    }
    Ok(())
}
