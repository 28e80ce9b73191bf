//! Flags where users type them, through the real binary: the network flags of a subcommand
//! that serves (`replay`, `bench`) before or after it, the log level anywhere, and a clear
//! error (status 2) for a server flag with a subcommand that has no use for it.

mod monitor_support;

use std::io::{BufRead, BufReader};
use std::net::TcpListener;
use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::Duration;

use monitor_support::{record_game, temp_path};
use spark_e2e::{Client, server_binary};
use spark_protocol::monitor::MonitorMessage;

/// A loopback port free a moment ago.
fn free_port() -> u16 {
    TcpListener::bind("127.0.0.1:0")
        .and_then(|l| l.local_addr())
        .expect("a free port")
        .port()
}

fn run(args: &[&str]) -> Output {
    Command::new(server_binary())
        .args(args)
        .env("RUST_LOG", "info")
        .stdin(Stdio::null())
        .output()
        .expect("run spark-server")
}

/// Starts `spark-server ARGS` as a replay server and returns its startup line, after checking
/// that a monitor on `port` gets the log's first line.
fn replay_on(args: &[&str], port: u16, first_line: &[u8]) -> String {
    let mut child = Command::new(server_binary())
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("start spark-server replay");
    let mut line = String::new();
    BufReader::new(child.stdout.take().expect("stdout"))
        .read_line(&mut line)
        .expect("a startup line");
    let mut m = Client::connect(format!("127.0.0.1:{port}").parse().unwrap());
    let got = m.recv_raw().expect("the first line of the log");
    assert_eq!(got, first_line, "{args:?}: replayed on port {port}");
    m.send("(killsim)");
    let end = std::time::Instant::now() + Duration::from_secs(10);
    while child.try_wait().ok().flatten().is_none() && std::time::Instant::now() < end {
        std::thread::sleep(Duration::from_millis(20));
    }
    let _ = child.kill();
    let _ = child.wait();
    line
}

#[test]
fn replay_listens_where_its_network_flags_say_on_either_side_of_it() {
    let log = temp_path("flags-replay.log");
    record_game(&log, &[(-5.0, 0.0)], 60);
    let first = std::fs::read(&log).unwrap();
    let first = first.split(|&b| b == b'\n').next().unwrap().to_vec();
    assert!(MonitorMessage::parse_bytes(&first).is_ok());
    let file = log.to_str().unwrap();
    for order in [
        [
            "replay",
            file,
            "--monitor-port",
            "PORT",
            "--bind",
            "127.0.0.1",
        ],
        [
            "--monitor-port",
            "PORT",
            "replay",
            file,
            "--bind",
            "127.0.0.1",
        ],
        [
            "--bind",
            "127.0.0.1",
            "--monitor-port",
            "PORT",
            "replay",
            file,
        ],
    ] {
        let port = free_port();
        let p = port.to_string();
        let args: Vec<&str> = order
            .iter()
            .map(|a| if *a == "PORT" { p.as_str() } else { a })
            .collect();
        let line = replay_on(&args, port, &first);
        assert!(
            line.contains(&format!("monitors 127.0.0.1:{port}")),
            "{args:?}: {line}"
        );
    }
}

#[test]
fn bench_serves_on_the_ports_given_on_either_side_of_it() {
    for before in [false, true] {
        let port = free_port();
        let p = port.to_string();
        let mut args = vec!["bench", "--agents", "1", "--cycles", "20"];
        let net = ["--agent-port", p.as_str(), "--log-level", "info"];
        if before {
            let mut a = net.to_vec();
            a.extend(args);
            args = a;
        } else {
            args.extend(net);
        }
        let o = run(&args);
        let (out, err) = (
            String::from_utf8_lossy(&o.stdout),
            String::from_utf8_lossy(&o.stderr),
        );
        assert!(o.status.success(), "{args:?}: {err}");
        assert!(out.contains("  1 agents:"), "{args:?}: {out}");
        // The bench's server said where it listens, and its own startup line agrees.
        assert!(
            err.contains(&format!("bench: server listening: agents 127.0.0.1:{port}")),
            "{args:?}: {err}"
        );
        assert!(
            err.contains(&format!("agents 127.0.0.1:{port}, monitors")),
            "{args:?}: the child's startup line at --log-level info: {err}"
        );
    }
}

#[test]
fn the_log_level_applies_wherever_it_stands() {
    let log = temp_path("flags-level.log");
    std::fs::write(&log, b"").unwrap();
    let png = temp_path("flags-level.png");
    let (log, png) = (log.to_str().unwrap(), png.to_str().unwrap());
    // An empty log fails the snapshot with an ERROR line, at any level but off.
    for args in [
        vec!["--log-level", "off", "snapshot", log, "--out", png],
        vec!["snapshot", log, "--out", png, "--log-level", "off"],
    ] {
        let o = run(&args);
        assert!(!o.status.success(), "{args:?}");
        assert!(
            o.stderr.is_empty(),
            "{args:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
    let o = run(&["snapshot", log, "--out", png, "--log-level", "error"]);
    assert!(String::from_utf8_lossy(&o.stderr).contains("ERROR"));
    // The server itself: no INFO line (the startup line is one) at warn.
    let quiet = server_startup_log(&["--log-level", "warn"]);
    assert!(!quiet.contains("INFO"), "{quiet}");
    let loud = server_startup_log(&["--log-level", "info"]);
    assert!(
        loud.contains("INFO") && loud.contains("listening"),
        "{loud}"
    );
}

/// The server's stderr from start to `(killsim)` with `flags`.
fn server_startup_log(flags: &[&str]) -> String {
    let err = temp_path(&format!("flags-{}.err", flags.join("-")));
    let mut child = Command::new(server_binary())
        .args([
            "--bind",
            "127.0.0.1",
            "--agent-port",
            "0",
            "--monitor-port",
            "0",
        ])
        .args(flags)
        .env_remove("RUST_LOG")
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(std::fs::File::create(&err).unwrap())
        .spawn()
        .expect("start spark-server");
    let mut line = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    let startup = spark_protocol::startup::StartupLine::parse(&line).expect("startup line");
    Client::connect(startup.monitors).send("(killsim)");
    let _ = child.wait();
    std::fs::read_to_string(&err).unwrap()
}

#[test]
fn a_server_flag_with_a_subcommand_that_does_not_use_it_is_a_clear_error() {
    let png = temp_path("flags-unused.png");
    let png = png.to_str().unwrap();
    for (args, flag) in [
        (
            vec!["replay", "game.log", "--agent-port", "3300"],
            "--agent-port",
        ),
        (vec!["--sync", "replay", "game.log"], "--sync"),
        (
            vec!["snapshot", "game.log", "--out", png, "--monitor-port", "1"],
            "--monitor-port",
        ),
        (vec!["--real-time", "bench"], "--real-time"),
    ] {
        let o = run(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains(&format!("{flag} has no effect on `spark-server")),
            "{args:?}: {err}"
        );
    }
    assert!(!Path::new(png).exists());
}
