//! Misbehaving monitors do not stop or slow a 22-agent game: one sends garbage of every kind
//! (reconnecting after the server closes it), one asks for full states and never reads.
//! Progress is counted in cycles, next to a monitor that reads everything.

mod monitor_support;

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::thread;
use std::time::Duration;

use monitor_support::Bot;
use spark_e2e::{Client, Server};
use spark_protocol::monitor::{MonitorMessage, SceneState};

const CYCLES: u64 = 300;

#[test]
fn garbage_and_silent_monitors_do_not_stop_a_22_agent_game() {
    let server = Server::start(&["--sync", "--no-real-time"]);
    // The silent monitor makes every update a full state (about 100 kB with 22 robots) and
    // reads none of it, so its socket and then its send queue fill.
    let mut silent = server.monitor();
    let stop = Arc::new(AtomicBool::new(false));
    let garbage = {
        let (addr, stop) = (server.monitor_addr, Arc::clone(&stop));
        thread::spawn(move || {
            let junk: [&[u8]; 6] = [
                b"(((((",
                b"\xff\xfe(agent)",
                b"(agent (team Left) (unum 1) (pos nan 0 0))",
                b"(nonsense 1 2)(ball (pos 1 2))",
                b")(",
                b"(kickOff Sideways)(playMode NoSuchMode)",
            ];
            let mut sent = 0u64;
            while !stop.load(Ordering::Relaxed) {
                let mut m = Client::connect(addr);
                for j in junk.iter().cycle().take(60) {
                    if m.try_send(j).is_err() {
                        break;
                    }
                    sent += 1;
                }
                // Unframed bytes: a huge length prefix, and the server closes the connection.
                let _ = m.send_raw(b"GET / HTTP/1.1\r\n\r\n");
                thread::sleep(Duration::from_millis(5));
            }
            sent
        })
    };
    let mut bots = Vec::new();
    for unum in 1..=11u32 {
        for team in ["TeamA", "TeamB"] {
            bots.push(Bot::start(&server, unum % 5, unum, team));
        }
    }
    // A monitor reading everything, counting updates.
    let updates = Arc::new(AtomicU64::new(0));
    let last = Arc::new(std::sync::Mutex::new(Vec::new()));
    let reader = {
        let (updates, last, stop) = (Arc::clone(&updates), Arc::clone(&last), Arc::clone(&stop));
        let mut m = server.monitor();
        thread::spawn(move || {
            let mut state = SceneState::new();
            let mut errors = 0;
            while !stop.load(Ordering::Relaxed) {
                let Ok(raw) = m.recv_raw() else { break };
                updates.fetch_add(1, Ordering::Relaxed);
                if let Ok(msg) = MonitorMessage::parse_bytes(&raw) {
                    if state.update(msg).is_err() {
                        errors += 1;
                    }
                } else {
                    errors += 1;
                }
                *last.lock().unwrap() = state.robots();
            }
            errors
        })
    };
    let start = bots[0].count();
    let mut n = 0u64;
    while n < CYCLES {
        n += 2;
        silent.send("(reqfullstate)");
        for b in &bots {
            b.wait_for(start + n);
        }
    }
    // Every agent went through every cycle; the reading monitor got an update every
    // second one.
    let got = updates.load(Ordering::Relaxed);
    assert!(got >= CYCLES / 2 - 10, "{got} updates in {CYCLES} cycles");
    stop.store(true, Ordering::Relaxed);
    let sent = garbage.join().unwrap();
    drop(bots);
    let errors = reader.join().unwrap();
    assert_eq!(errors, 0, "the reading monitor's stream stayed whole");
    assert_eq!(last.lock().unwrap().len(), 22, "it sees all 22 robots");
    let log = server.log();
    assert!(
        log.contains("send queue full"),
        "the silent monitor was really backed up"
    );
    assert!(
        log.contains("malformed message ("),
        "garbage was read and logged"
    );
    assert!(sent > 100, "garbage sent: {sent}");
    eprintln!("{got} updates to the reading monitor, {sent} garbage messages");
}
