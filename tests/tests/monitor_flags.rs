//! Monitor-port flags through the real binary: `--no-trainer` refuses trainer commands (log
//! line, no effect) while the scene stream flows; `--monitor-bind` puts the monitor port on
//! another address than the agents'.

mod monitor_support;

use std::net::{SocketAddr, TcpStream};
use std::time::Duration;

use monitor_support::Bot;
use spark_e2e::Server;
use spark_protocol::monitor::{MonitorMessage, SceneState};

#[test]
fn no_trainer_refuses_trainer_commands_and_the_stream_flows() {
    let mut server = Server::start(&["--sync", "--no-real-time", "--ground-truth", "--no-trainer"]);
    assert!(server.startup_line.contains("no trainer"));
    let bot = Bot::start(&server, 0, 1, "Solo");
    bot.wait_for(20);
    let before = bot.position();
    let mut m = server.monitor();
    let mut state = SceneState::new();
    let first = MonitorMessage::parse_bytes(&m.recv_raw().unwrap()).unwrap();
    assert!(first.is_full());
    state.update(first).unwrap();
    m.send("(agent (team Left) (unum 1) (move 5 5 0.4 0))(killsim)");
    m.send("(playMode PlayOn)(setJoints (team Left) (unum 1) (hj1 40))");
    // A monitor's own requests still pass.
    m.send("(init)(reqfullstate)");
    let sent_at = bot.count();
    bot.wait_for(sent_at + 100);
    let after = bot.position();
    assert!(
        (after[0] - before[0]).abs() < 0.1 && (after[1] - before[1]).abs() < 0.1,
        "the robot was not moved: {before:?} -> {after:?}"
    );
    assert!(server.is_running(), "killsim was refused");
    // The stream flows: updates keep coming, and the requested full state among them.
    let mut full = 0;
    for _ in 0..40 {
        let msg = MonitorMessage::parse_bytes(&m.recv_raw().unwrap()).unwrap();
        full += usize::from(msg.is_full());
        state.update(msg).unwrap();
    }
    assert!(full >= 1, "reqfullstate still answered");
    assert_eq!(state.robots().len(), 1);
    let log = server.log();
    for refused in ["(agent", "(killsim)", "(playMode PlayOn)", "(setJoints"] {
        assert!(
            log.lines()
                .any(|l| l.contains("--no-trainer") && l.contains(refused)),
            "no refusal logged for {refused}: {log}"
        );
    }
    assert!(!log.contains("(reqfullstate) refused"));
}

#[test]
fn monitor_bind_puts_the_monitor_port_on_its_own_address() {
    let server = Server::start(&["--monitor-bind", "127.0.0.2"]);
    assert_eq!(server.agent_addr.ip().to_string(), "127.0.0.1");
    assert_eq!(server.monitor_addr.ip().to_string(), "127.0.0.2");
    let mut m = server.monitor();
    let msg = MonitorMessage::parse_bytes(&m.recv_raw().unwrap()).unwrap();
    assert!(msg.is_full(), "a monitor on 127.0.0.2 gets its full state");
    // Nothing listens for monitors on the agents' address.
    let other = SocketAddr::new(server.agent_addr.ip(), server.monitor_addr.port());
    assert!(
        TcpStream::connect_timeout(&other, Duration::from_secs(5)).is_err(),
        "monitor port not on {other}"
    );
    // Agents still connect on theirs.
    let bot = Bot::start(&server, 0, 1, "Bound");
    bot.wait_for(5);
}
