//! The peer process of the benchmark: publishes `count` messages, or serves until its stdin
//! closes.

use std::io::Read;
use std::time::{Duration, Instant};

use zenoh::Wait;
use zenoh::qos::CongestionControl;

use super::{BenchError, PeerKind, zenoh};
use crate::env::{serve_env, serve_envs};
use crate::msg::Transition;
use crate::{Bus, Env, Name, codec};

/// Plays `kind` on `key`: publishers send `count` messages once a subscriber matches and
/// return; servers answer until stdin closes. [`PeerKind::Env`] serves `make(0)`,
/// [`PeerKind::VecEnv`] `make(k)` for slots k in `0..count`.
pub fn peer<E>(
    bus: &Bus,
    kind: PeerKind,
    key: &str,
    count: u64,
    make: impl Fn(u64) -> E,
) -> Result<(), BenchError>
where
    E: Env + Send + 'static,
{
    let session = bus.session();
    match kind {
        PeerKind::Raw8 | PeerKind::RawEqual | PeerKind::Typed => {
            let tr = Transition::example();
            let len = if kind == PeerKind::Raw8 {
                8
            } else {
                codec::encode(&tr)?.len()
            };
            let raw = session
                .declare_publisher(key.to_owned())
                .congestion_control(CongestionControl::Block)
                .wait()
                .map_err(zenoh)?;
            let typed = bus.publisher::<Transition>(key.to_owned())?;
            let deadline = Instant::now() + Duration::from_secs(20);
            while !raw.matching_status().wait().map_err(zenoh)?.matching() {
                if Instant::now() > deadline {
                    return Err(BenchError::NoSubscriber(key.to_owned()));
                }
                std::thread::sleep(Duration::from_millis(10));
            }
            let payload = vec![7u8; len];
            let mut t = tr;
            for i in 0..count {
                if kind == PeerKind::Typed {
                    t.t = i;
                    typed.put(&t)?;
                } else {
                    raw.put(payload.clone()).wait().map_err(zenoh)?;
                }
            }
            // Let the last batch leave before the session closes.
            bus.close()?;
        }
        PeerKind::RawQueryable => {
            let _q = session
                .declare_queryable(key.to_owned())
                .callback(|q| {
                    let _ = q.reply(q.key_expr().clone(), vec![0u8; 8]).wait();
                })
                .wait()
                .map_err(zenoh)?;
            let _ = std::io::stdin().read_to_end(&mut Vec::new());
        }
        PeerKind::RawEcho => {
            let pong = session
                .declare_publisher(format!("{key}/pong"))
                .congestion_control(CongestionControl::Block)
                .express(true)
                .wait()
                .map_err(zenoh)?;
            let _sub = session
                .declare_subscriber(format!("{key}/ping"))
                .callback(move |s| {
                    let _ = pong.put(s.payload().clone()).wait();
                })
                .wait()
                .map_err(zenoh)?;
            let _ = std::io::stdin().read_to_end(&mut Vec::new());
        }
        PeerKind::TcpEcho => {
            use std::io::Write;
            let mut stream = std::net::TcpStream::connect(key).map_err(BenchError::Tcp)?;
            stream.set_nodelay(true).map_err(BenchError::Tcp)?;
            let mut frame = [0u8; 8];
            while stream.read_exact(&mut frame).is_ok() {
                stream.write_all(&frame).map_err(BenchError::Tcp)?;
            }
        }
        PeerKind::Env => {
            let _served = serve_env(bus, &Name::new("env", "bench")?, make(0))?;
            let _ = std::io::stdin().read_to_end(&mut Vec::new());
        }
        PeerKind::VecEnv => {
            let envs = (0..count.max(1)).map(make).collect();
            let _served = serve_envs(bus, &Name::new("env", "bench-vec")?, envs)?;
            let _ = std::io::stdin().read_to_end(&mut Vec::new());
        }
    }
    Ok(())
}
