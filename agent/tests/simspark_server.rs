//! A learned policy plays where teams play: against a server that speaks only SimSpark's
//! protocol. The test puts a proxy in front of a real `spark-server` that takes away everything
//! SimSpark does not have (the `setJoints` and `groundTruth` trainer commands, and the
//! `mypos`/`myorien`/`myquat` ground truth in perceptions); the agent resets its episodes with
//! SimSpark's own `move` and its motors, estimates its tilt from GYR and ACC, and says what it
//! could not reset.

use std::net::{SocketAddr, TcpListener, TcpStream};
use std::process::Command;
use std::sync::Arc;
use std::time::Duration;

use spark_agent::env::reset::ResetReport;
use spark_agent::evaluate::{Driver, EvalWorld, evaluate};
use spark_agent::servers::{ServerProcess, ServerSpec};
use spark_agent::train::settings::ClipSource;
use spark_agent::train::{Budget, RunSettings, ServerAddress, TrainOptions, train};
use spark_e2e::Client;

/// The top-level s-expressions of a message, as text.
fn expressions(text: &str) -> Vec<&str> {
    let (mut out, mut depth, mut start) = (Vec::new(), 0usize, None);
    for (i, c) in text.char_indices() {
        match c {
            '(' => {
                if depth == 0 {
                    start = Some(i);
                }
                depth += 1;
            }
            ')' => {
                depth = depth.saturating_sub(1);
                if depth == 0 {
                    if let Some(s) = start.take() {
                        out.push(&text[s..=i]);
                    }
                }
            }
            _ => {}
        }
    }
    out
}

/// Keeps the top-level expressions whose head is not in `drop`.
fn without(text: &str, drop: &[&str]) -> String {
    expressions(text)
        .into_iter()
        .filter(|e| {
            let head = e[1..].split([' ', '(', ')']).next().unwrap_or("");
            !drop.contains(&head)
        })
        .collect()
}

/// Forwards frames from `from` to `to`, each through `filter` (blocking reads: no timeout).
fn pump(from: TcpStream, to: TcpStream, filter: fn(&str) -> String) {
    std::thread::spawn(move || {
        let (mut from, mut to) = (Client { stream: from }, Client { stream: to });
        while let Ok(f) = from.recv_raw() {
            let text = String::from_utf8_lossy(&f);
            if to.try_send(filter(&text).as_bytes()).is_err() {
                break;
            }
        }
        let _ = to.stream.shutdown(std::net::Shutdown::Both);
    });
}

/// Accepts connections on `listener` forever and joins each to `server` through the filters.
fn proxy(
    listener: TcpListener,
    server: SocketAddr,
    up: fn(&str) -> String,
    down: fn(&str) -> String,
) {
    std::thread::spawn(move || {
        for client in listener.incoming().flatten() {
            let Ok(real) = TcpStream::connect(server) else {
                continue;
            };
            pump(client.try_clone().unwrap(), real.try_clone().unwrap(), up);
            pump(real, client, down);
        }
    });
}

fn same(text: &str) -> String {
    text.to_string()
}

/// Perceptions as SimSpark sends them: no ground truth.
fn no_ground_truth(text: &str) -> String {
    without(text, &["mypos", "myorien", "myquat"])
}

/// Trainer commands as SimSpark knows them: no Spark-RS extensions.
fn no_extensions(text: &str) -> String {
    without(text, &["setJoints", "groundTruth"])
}

/// A real server behind a proxy that makes it look like SimSpark.
fn simspark_like() -> (ServerProcess, ServerAddress) {
    let server = ServerProcess::spawn(&ServerSpec {
        binary: spark_e2e::server_binary(),
        flags: Vec::new(),
        log: None,
    })
    .expect("server starts");
    let agent = TcpListener::bind("127.0.0.1:0").unwrap();
    let monitor = TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = ServerAddress {
        agent: agent.local_addr().unwrap(),
        monitor: monitor.local_addr().unwrap(),
    };
    proxy(agent, server.agent, same, no_ground_truth);
    proxy(monitor, server.monitor, no_extensions, same);
    (server, addr)
}

#[test]
fn the_proxy_takes_away_what_simspark_does_not_have() {
    let text =
        "(time (now 1.00))(mypos 1 2 3)(myorien 4)(myquat 1 0 0 0)(GYR (n torso) (rt 0 0 0))";
    assert_eq!(
        no_ground_truth(text),
        "(time (now 1.00))(GYR (n torso) (rt 0 0 0))"
    );
    assert_eq!(
        no_extensions(
            "(agent (team Left) (unum 1) (move 0 0 0.4 0))(setJoints (team Left) (hj1 3))"
        ),
        "(agent (team Left) (unum 1) (move 0 0 0.4 0))"
    );
}

#[test]
fn episodes_reset_and_play_without_extensions_or_ground_truth() {
    let (_server, addr) = simspark_like();
    let mut settings = RunSettings::new(ClipSource::Handmade("wave".into()));
    settings.max_steps = 100;
    let mut config = settings.env_config(None);
    config.timeout = Duration::from_secs(5);
    let reference = Arc::new(settings.reference().unwrap());
    let report = evaluate(
        &Driver::Baseline,
        Arc::clone(&reference),
        config,
        &EvalWorld::External(addr),
        1,
        None,
    )
    .expect("an episode plays on a SimSpark-like server");
    let e = &report.episodes[0];
    assert_eq!(e.steps, 100, "{e:?}");
    assert!(!e.fallen);
    // The baseline follows the wave as it does with the extensions (within a few degrees).
    assert!(e.tracking_deg < 3.0, "tracking {:.2}°", e.tracking_deg);
    match report.reset.expect("a reset report") {
        ResetReport::Trainer {
            joint_error_deg,
            ground_truth,
            ..
        } => {
            assert!(!ground_truth);
            assert!(joint_error_deg < 3.0, "{joint_error_deg:.2}°");
        }
        other => panic!("reset with extensions on a server without them: {other:?}"),
    }
}

#[test]
fn eval_of_a_learned_policy_against_a_simspark_server_says_what_it_could_not_reset() {
    let dir = tempfile::tempdir().unwrap();
    let mut settings = RunSettings::new(ClipSource::Handmade("wave".into()));
    settings.workers = 1;
    settings.max_steps = 60;
    train(
        &settings,
        &TrainOptions {
            out: dir.path().to_path_buf(),
            resume: false,
            budget: Budget {
                minutes: None,
                steps: Some(200),
            },
            servers: Vec::new(),
            server_binary: Some(spark_e2e::server_binary()),
            checkpoint_every: 1_000,
            progress: false,
        },
        Arc::new(std::sync::atomic::AtomicBool::new(false)),
    )
    .expect("a short run");
    let (_server, addr) = simspark_like();
    let o = Command::new(env!("CARGO_BIN_EXE_spark-agent"))
        .args(["eval", "--policy"])
        .arg(dir.path())
        .args(["--episodes", "1", "--server"])
        .arg(format!("{}/{}", addr.agent, addr.monitor.port()))
        .output()
        .expect("spark-agent runs");
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{out}\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(out.contains("policy: could not reset exactly"), "{out}");
    assert!(
        out.contains("no setJoints") && out.contains("no ground truth"),
        "{out}"
    );
    assert!(out.contains("policy: 1 episodes"), "{out}");
}
