//! Training controls on the monitor port: agent pos/move, setJoints, groundTruth, killsim.

use std::time::Duration;

use spark_e2e::{Server, handshake, joint, mypos};

#[test]
fn monitor_moves_poses_and_reports_ground_truth() {
    let mut server = Server::start(&["--train"]);
    let (mut a, _) = handshake(&server, "rsg/agent/nao/nao.rsg", 3, "Gym");
    let p = a.recv();
    assert!(mypos(&p).is_none(), "no ground truth unless asked for");
    let mut m = server.monitor();
    m.send(
        "(groundTruth (team Left) (unum 3))(setJoints (team Left) (unum 3) (hj1 30) (rlj4 -20))",
    );
    // Within the own half: before kick-off the referee sends robots back into it.
    m.send("(agent (team Left) (unum 3) (move -2 1 0.385 -90))");
    // Trainer commands act at the next cycle's apply phase; give them time to arrive.
    std::thread::sleep(Duration::from_millis(200));
    a.send("(syn)");
    let p = a.recv();
    let pos = mypos(&p).expect("ground truth on");
    assert!(
        (pos[0] + 2.0).abs() < 0.05 && (pos[1] - 1.0).abs() < 0.05,
        "moved: {pos:?}"
    );
    assert!(
        (joint(&p, "hj1") - 30.0).abs() < 1.0,
        "hj1 {}",
        joint(&p, "hj1")
    );
    assert!(
        (joint(&p, "rlj4") + 20.0).abs() < 1.0,
        "rlj4 {}",
        joint(&p, "rlj4")
    );
    m.send("(groundTruth (enable 0))");
    std::thread::sleep(Duration::from_millis(200));
    a.send("(syn)");
    assert!(mypos(&a.recv()).is_none(), "ground truth off again");
    m.send("(killsim)");
    assert!(
        server.wait_exit(Duration::from_secs(10)),
        "killsim stops the server"
    );
}

#[test]
fn real_time_mode_keeps_fifty_cycles_per_second() {
    let server = Server::start(&["--sync", "--real-time"]);
    let (mut a, _) = handshake(&server, "rsg/agent/nao/nao.rsg", 1, "Clock");
    a.recv();
    let start = std::time::Instant::now();
    for _ in 0..50 {
        a.send("(syn)");
        a.recv();
    }
    let secs = start.elapsed().as_secs_f64();
    assert!((0.9..1.3).contains(&secs), "50 cycles took {secs:.3} s");
}

/// Reads a trainer connection's monitor stream in a thread: acknowledgements go to the
/// channel, every other message must be a scene update that fits (so the stream stays
/// readable for a monitor with acknowledgements in it).
fn acks(m: spark_e2e::Client) -> std::sync::mpsc::Receiver<String> {
    use spark_protocol::monitor::SceneState;
    let (tx, rx) = std::sync::mpsc::channel();
    let mut state = SceneState::new();
    spark_e2e::read_monitor(m, move |raw, parsed| {
        let message = parsed
            .unwrap_or_else(|e| panic!("monitor message ({e}): {}", String::from_utf8_lossy(raw)));
        if let Some(id) = message.ack_id() {
            let _ = tx.send(id.to_owned());
        } else {
            state.update(message).expect("the update fits the scene");
        }
    });
    rx
}

/// `(ack ID)` gives trainer commands a defined order against the agent's `(syn)`: the
/// answer comes once the commands before it are taken in, and they then run in the cycle the
/// agent's next `(syn)` completes. Thirty moves in a row, with no sleep anywhere, each show
/// in the perception of that cycle: the next one with exact timing, the one after with
/// SimSpark's.
#[test]
fn acknowledged_trainer_commands_land_in_the_cycle_of_the_next_syn() {
    for (timing, perceptions) in [("exact", 1), ("simspark", 2)] {
        let server = Server::start(&[
            "--sync",
            "--no-real-time",
            "--timing",
            timing,
            "--ground-truth",
        ]);
        let (mut a, _) = handshake(&server, "rsg/agent/nao/nao.rsg", 1, "Ack");
        a.recv();
        let mut m = server.monitor();
        let answers = acks(spark_e2e::Client {
            stream: m.stream.try_clone().expect("clone"),
        });
        for k in 0..30 {
            let x = -1.0 - 0.1 * f64::from(k);
            m.send(&format!(
                "(agent (team Left) (unum 1) (move {x} 0.5 0.5 -90))(ack {k})"
            ));
            let id = answers
                .recv_timeout(spark_e2e::RECV_TIMEOUT)
                .expect("acknowledged");
            assert_eq!(id, k.to_string());
            let mut p = None;
            for _ in 0..perceptions {
                a.send("(syn)");
                p = Some(a.recv());
            }
            let pos = mypos(&p.unwrap()).expect("ground truth");
            assert!(
                (pos[0] - x).abs() < 0.01 && (pos[1] - 0.5).abs() < 0.01,
                "{timing}, move {k} to x {x}: torso at {pos:?}"
            );
        }
    }
}

/// An acknowledgement asks for nothing in the game, so `--no-trainer` answers it too.
#[test]
fn acknowledgements_pass_without_the_trainer() {
    let server = Server::start(&["--no-trainer"]);
    let mut m = server.monitor();
    let answers = acks(spark_e2e::Client {
        stream: m.stream.try_clone().expect("clone"),
    });
    m.send("(playMode PlayOn)(ack first)");
    assert_eq!(
        answers.recv_timeout(spark_e2e::RECV_TIMEOUT).as_deref(),
        Ok("first")
    );
    assert!(server.log().contains("trainer commands are off"));
}
