//! Many clients, any input: bursts of connections, connect/abort cycles with closes in the
//! middle of a frame, and a client sending garbage next to one keeping its sync stream.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::thread;
use std::time::Duration;

use spark_e2e::{Client, Server, handshake};
use spark_protocol::agent::Perception;

const SYNC: &[&str] = &["--sync", "--no-real-time"];

/// A steady agent answering every perception with `(syn)` until told to stop; returns its
/// perceptions.
fn steady(server: &Server, stop: Arc<AtomicBool>) -> thread::JoinHandle<Vec<Perception>> {
    let (mut a, first) = handshake(server, "rsg/agent/nao/nao.rsg", 1, "Steady");
    thread::spawn(move || {
        let mut seen = vec![first];
        while !stop.load(Ordering::Relaxed) {
            seen.push(a.recv());
            a.send("(syn)");
        }
        seen
    })
}

/// Complete and in order: every perception parses, has all 22 joints, and time advances by
/// exactly one cycle from each to the next.
fn assert_complete_and_in_order(seen: &[Perception]) {
    assert!(seen.len() > 20, "only {} perceptions", seen.len());
    for (i, w) in seen.windows(2).enumerate() {
        let (t0, t1) = (w[0].time().unwrap(), w[1].time().unwrap());
        assert!(
            (t1 - t0 - 0.02).abs() < 1e-6,
            "perception {i}: time {t0} then {t1}"
        );
        assert_eq!(w[1].hinge_joints().count(), 22);
    }
}

#[test]
fn twenty_two_agents_in_one_burst() {
    let server = Server::start(SYNC);
    let addr = server.agent_addr;
    let barrier = Arc::new(std::sync::Barrier::new(22));
    let handles: Vec<_> = (0..22u32)
        .map(|i| {
            let barrier = Arc::clone(&barrier);
            thread::spawn(move || {
                barrier.wait();
                let mut c = Client::connect(addr);
                c.send(&format!("(scene rsg/agent/nao/nao_hetero.rsg {})", i % 5));
                let first = c.recv();
                let team = if i % 2 == 0 { "Even" } else { "Odd" };
                c.send(&format!("(init (unum 0)(teamname {team}))(syn)"));
                let mut seen = vec![first];
                for _ in 0..30 {
                    seen.push(c.recv());
                    c.send("(syn)");
                }
                let unums: Vec<i64> = seen
                    .iter()
                    .filter_map(|p| p.game_state().and_then(|g| g.unum))
                    .collect();
                (seen, unums)
            })
        })
        .collect();
    let mut numbers = std::collections::BTreeSet::new();
    for (i, h) in handles.into_iter().enumerate() {
        let (seen, unums) = h.join().expect("agent thread");
        for w in seen.windows(2) {
            let (t0, t1) = (w[0].time().unwrap(), w[1].time().unwrap());
            assert!(t1 > t0, "agent {i}: time goes {t0} → {t1}");
        }
        assert_eq!(unums.len(), 1, "agent {i}: unum announced once");
        numbers.insert((i % 2, unums[0]));
    }
    assert_eq!(numbers.len(), 22, "every agent got its own number");
}

#[test]
fn connect_abort_cycles_leave_a_sync_stream_intact() {
    let server = Server::start(SYNC);
    let stop = Arc::new(AtomicBool::new(false));
    let steady = steady(&server, Arc::clone(&stop));
    for i in 0..200 {
        let mut c = Client::connect(server.agent_addr);
        match i % 5 {
            0 => {}
            1 => {
                // Half a frame, then gone.
                let _ = c.send_raw(&[0, 0, 0, 40, b'(', b's', b'c']);
            }
            2 => {
                let _ = c.try_send(b"(scene rsg/agent/nao/nao.rsg)");
            }
            3 => {
                // Build a robot, take a perception, then close mid-frame.
                let _ = c.try_send(b"(scene rsg/agent/nao/nao_hetero.rsg 3)");
                let _ = c.recv_raw();
                let _ = c.send_raw(&[0, 0, 0, 9, b'(', b's']);
            }
            _ => {
                let _ = c
                    .try_send(b"(scene rsg/agent/nao/nao.rsg)(init (unum 0)(teamname Churn))(syn)");
                let _ = c.send_raw(&[0, 0]);
            }
        }
        drop(c);
    }
    thread::sleep(Duration::from_millis(200));
    stop.store(true, Ordering::Relaxed);
    let seen = steady.join().expect("steady agent");
    assert_complete_and_in_order(&seen);
}

#[test]
fn garbage_next_to_a_sync_stream() {
    let server = Server::start(SYNC);
    let stop = Arc::new(AtomicBool::new(false));
    let steady = steady(&server, Arc::clone(&stop));

    let (mut g, _) = handshake(&server, "rsg/agent/nao/nao.rsg", 2, "Steady");
    let bad: &[&[u8]] = &[
        b"(he1 2",
        b"((((((((",
        b")))",
        b"(he1 nan)(he2 inf)(syn)",
        b"(he1 1e999)(syn)",
        b"(nosuch 1.0)(syn)",
        b"(warp (x 1))(syn)",
        b"(scene rsg/agent/nao/nao.rsg)(syn)",
        b"(init (unum 12)(teamname Steady))(syn)",
        b"(init (unum -3)(teamname Other))(syn)",
        b"(beam nan 0 0)(syn)",
        b"\xff\xfe\x00garbage\x01",
        b"",
        b"(say \"unterminated)(syn)",
    ];
    // Once slowly, so each problem gets its log line, then as a flood (whose lines the
    // server stops writing after a while).
    for m in bad {
        let _ = g.try_send(m);
        thread::sleep(Duration::from_millis(5));
    }
    for _ in 0..50 {
        for m in bad {
            let _ = g.try_send(m);
        }
    }
    // Unframed garbage: the length prefix this makes is over 1 MiB, so the server closes.
    let _ = g.send_raw(b"GET / HTTP/1.1\r\nHost: x\r\n\r\n");
    assert!(
        g.closed_within(Duration::from_secs(5)),
        "garbage connection closed"
    );

    // An oversized frame announced by another client closes that client only.
    let mut big = server.agent();
    let _ = big.send_raw(&(2u32 << 20).to_be_bytes());
    let _ = big.send_raw(&[b'('; 1000]);
    assert!(
        big.closed_within(Duration::from_secs(5)),
        "oversized frame closes"
    );

    thread::sleep(Duration::from_millis(200));
    stop.store(true, Ordering::Relaxed);
    let seen = steady.join().expect("steady agent");
    assert_complete_and_in_order(&seen);
    let log = server.log();
    for needle in [
        "malformed message",
        "read as NaN (C's atof)",
        "non-finite value ignored",
        "unknown effector",
        "second scene",
        "outside 1-11",
        "exceeds the maximum",
    ] {
        assert!(log.contains(needle), "log mentions {needle:?}:\n{log}");
    }
}

#[test]
fn silent_agent_is_disconnected_after_the_sync_timeout() {
    let server = Server::start(&["--sync", "--no-real-time", "--sync-timeout", "0.5"]);
    let stop = Arc::new(AtomicBool::new(false));
    let steady = steady(&server, Arc::clone(&stop));
    let (mut silent, _) = handshake(&server, "rsg/agent/nao/nao.rsg", 5, "Steady");
    // It answers nothing more: the server must drop it and carry on.
    let _ = silent.recv_raw();
    assert!(
        silent.closed_within(Duration::from_secs(5)),
        "silent agent closed"
    );
    thread::sleep(Duration::from_millis(200));
    stop.store(true, Ordering::Relaxed);
    let seen = steady.join().expect("steady agent");
    assert_complete_and_in_order(&seen);
    assert!(
        server.log().contains("no (syn) for 0.5 s"),
        "{}",
        server.log()
    );
}
