//! A TCP relay that delays every byte by a fixed time in each direction: latency on a link
//! where the kernel has no `netem` qdisc (this CI's has none), at the cost of one hop.

use std::io::{Read, Write};
use std::net::{Shutdown, SocketAddr, TcpListener, TcpStream};
use std::sync::mpsc;
use std::time::{Duration, Instant};

/// A running relay; its threads end with the process (tests are short-lived).
#[derive(Debug)]
pub struct Relay {
    /// Where it listens, as a Zenoh endpoint (`tcp/ADDR:PORT`).
    pub endpoint: String,
}

/// Listens on `listen` (port 0: any) and relays each connection to `target`, every chunk
/// delivered `delay` after it arrived, in order.
pub fn delay_relay(listen: SocketAddr, target: SocketAddr, delay: Duration) -> Relay {
    let listener = TcpListener::bind(listen).expect("the relay binds");
    let addr = listener.local_addr().expect("the relay's address");
    std::thread::spawn(move || {
        for inbound in listener.incoming().map_while(Result::ok) {
            let Ok(outbound) = TcpStream::connect(target) else {
                continue;
            };
            for (from, to) in [
                (inbound.try_clone(), outbound.try_clone()),
                (outbound.try_clone(), inbound.try_clone()),
            ] {
                if let (Ok(from), Ok(to)) = (from, to) {
                    pump(from, to, delay);
                }
            }
        }
    });
    Relay {
        endpoint: format!("tcp/{addr}"),
    }
}

/// Copies `from` to `to`, each chunk held back until `delay` after it was read.
fn pump(mut from: TcpStream, mut to: TcpStream, delay: Duration) {
    let _ = from.set_nodelay(true);
    let _ = to.set_nodelay(true);
    let (tx, rx) = mpsc::channel::<(Instant, Vec<u8>)>();
    std::thread::spawn(move || {
        let mut buf = vec![0u8; 64 * 1024];
        while let Ok(n) = from.read(&mut buf) {
            if n == 0
                || tx
                    .send((Instant::now() + delay, buf[..n].to_vec()))
                    .is_err()
            {
                break;
            }
        }
    });
    std::thread::spawn(move || {
        for (due, bytes) in rx {
            std::thread::sleep(due.saturating_duration_since(Instant::now()));
            if to.write_all(&bytes).is_err() {
                break;
            }
        }
        let _ = to.shutdown(Shutdown::Write);
    });
}
