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
