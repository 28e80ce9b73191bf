//! Warning floods over real sockets: a thousand aborted connections, agents and monitors
//! alike, or a client sending garbage in a loop, leave the first few warnings of the kind in
//! the log in full and a count for the rest, written when the server stops, so every one is
//! accounted for and the log stays short.

use std::io::{Read, Write};
use std::net::{Shutdown, TcpStream};
use std::time::Duration;

use spark_e2e::Server;

/// Full lines containing `needle`, and the sum of the counts in the summary lines of `kind`.
fn shown_and_counted(log: &str, needle: &str, kind: &str) -> (usize, u64) {
    let shown = log
        .lines()
        .filter(|l| l.contains(needle) && !l.contains("more like this"))
        .count();
    let prefix = format!("{kind}: ");
    let counted = log
        .lines()
        .filter_map(|l| l.split_once(&prefix).map(|(_, rest)| rest))
        .filter(|rest| rest.contains("more like this"))
        .filter_map(|rest| rest.split_whitespace().next()?.parse::<u64>().ok())
        .sum();
    (shown, counted)
}

fn stop(mut server: Server) -> String {
    server.monitor().send("(killsim)");
    assert!(
        server.wait_exit(Duration::from_secs(20)),
        "killsim stops it"
    );
    server.log()
}

#[test]
fn a_thousand_aborted_connections_write_a_few_lines_and_a_count() {
    let server = Server::start(&["--sync", "--no-real-time"]);
    for i in 0..1000 {
        // Half agents, half monitors: each announces a 9-byte frame, sends 2 bytes, closes.
        let addr = if i % 2 == 0 {
            server.agent_addr
        } else {
            server.monitor_addr
        };
        let mut s = TcpStream::connect(addr).expect("connect");
        s.write_all(&[0, 0, 0, 9, b'(', b's']).expect("write");
        // The server closes the connection once it has read the cut frame (and warned):
        // waiting for that keeps every warning before the stop.
        s.shutdown(Shutdown::Write).expect("shutdown");
        s.set_read_timeout(Some(Duration::from_secs(10))).unwrap();
        let mut rest = Vec::new();
        let _ = s.read_to_end(&mut rest);
    }
    let log = stop(server);
    let (shown, counted) = shown_and_counted(
        &log,
        "stream ended inside a frame",
        "bad frame from a client",
    );
    assert!(
        (1..=10).contains(&shown),
        "{shown} full lines (the first ones):\n{log}"
    );
    assert_eq!(
        shown as u64 + counted,
        1000,
        "every aborted connection shown or counted:\n{log}"
    );
    assert!(log.lines().count() < 30, "a short log:\n{log}");
}

#[test]
fn one_client_sending_garbage_in_a_loop_is_summarised() {
    let server = Server::start(&["--sync", "--no-real-time"]);
    for (mut c, garbage) in [(server.agent(), "((("), (server.monitor(), ")(")] {
        for _ in 0..500 {
            c.send(garbage);
        }
        // Read to the end once the server closes: every message has been read by then.
        c.stream.shutdown(Shutdown::Write).expect("shutdown");
        let _ = c.stream.read_to_end(&mut Vec::new());
    }
    let log = stop(server);
    let (shown, counted) =
        shown_and_counted(&log, "malformed message", "malformed message from a client");
    assert!((1..=10).contains(&shown), "{shown} full lines:\n{log}");
    assert_eq!(shown as u64 + counted, 1000, "{log}");
}
