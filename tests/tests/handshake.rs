//! Handshake: scene, the first perception, init, and what a standing robot perceives.

use spark_e2e::{Server, handshake};
use spark_protocol::agent::{Percept, Side};

const SYNC: &[&str] = &["--sync", "--no-real-time"];

fn check_type(server: &Server, scene: &str, unum: u32, hinges: usize, side: Side) {
    let (mut a, first) = handshake(server, scene, unum, "Alpha");
    // The first perception comes once the robot is built: time, GS without unum, joints.
    assert!(first.time().is_some());
    let gs = first.game_state().expect("GS");
    assert_eq!((gs.unum, gs.team), (None, None));
    assert_eq!(first.hinge_joints().count(), hinges, "{scene}");
    assert!(matches!(first.percepts[0], Percept::Time(_)));
    assert!(matches!(first.percepts[1], Percept::GameState(_)));

    // GS carries unum and team exactly once, in the perception after init.
    let after_init = a.recv();
    let gs = after_init.game_state().expect("GS");
    assert_eq!(gs.unum, Some(i64::from(unum)));
    assert_eq!(gs.team, Some(side));
    // With one solver iteration (the world's default since 112834e) a placed robot rings for
    // about a second: ACC swings by up to 3 m/s² sideways at under 1.5° of tilt. Standing
    // percepts are checked once it has settled (1.5 s).
    for _ in 0..75 {
        a.send("(syn)");
        let p = a.recv();
        assert_eq!(p.game_state().and_then(|g| g.unum), None);
        assert_eq!(p.hinge_joints().count(), hinges);
    }
    a.send("(syn)");
    let p = a.recv();
    let gyr = p.gyro().expect("GYR").value;
    assert!(
        gyr.iter().all(|v| v.abs() < 5.0),
        "standing robot turns: {gyr:?}"
    );
    let acc = p.accelerometer().expect("ACC").value;
    assert!(
        acc[0].abs() < 0.5 && acc[1].abs() < 0.5 && (acc[2] - 9.81).abs() < 0.5,
        "ACC of a standing robot: {acc:?}"
    );
    let feet: Vec<&str> = p.force_resistances().map(|f| f.name.as_str()).collect();
    assert!(
        feet.contains(&"lf") && feet.contains(&"rf"),
        "FRP of both feet: {feet:?}"
    );
    for f in p
        .force_resistances()
        .filter(|f| f.name == "lf" || f.name == "rf")
    {
        assert!(f.force[2] > 5.0, "foot carries weight: {f:?}");
    }
}

#[test]
fn type0_and_type4_handshake() {
    let server = Server::start(SYNC);
    assert!(
        server.startup_line.contains("sync, no real time"),
        "{}",
        server.startup_line
    );
    check_type(&server, "rsg/agent/nao/nao.rsg", 1, 22, Side::Left);
    check_type(&server, "rsg/agent/nao/nao_hetero.rsg 4", 2, 24, Side::Left);
}

#[test]
fn second_team_is_right_and_third_refused() {
    let server = Server::start(SYNC);
    let (mut a, _) = handshake(&server, "rsg/agent/nao/nao.rsg", 0, "A");
    assert_eq!(a.recv().game_state().unwrap().team, Some(Side::Left));
    // In sync mode every robot's agent must answer each cycle while the next one joins.
    let mut others = Vec::new();
    for (team, scene) in [
        ("B", "rsg/agent/nao/nao_hetero.rsg 2"),
        ("C", "rsg/agent/nao/nao.rsg"),
    ] {
        let mut n = server.agent();
        n.send(&format!("(scene {scene})"));
        // Let the scene reach the server before the (syn)s that end this cycle.
        std::thread::sleep(std::time::Duration::from_millis(100));
        a.send("(syn)");
        for o in &mut others {
            let o: &mut spark_e2e::Client = o;
            o.send("(syn)");
        }
        a.recv();
        for o in &mut others {
            let o: &mut spark_e2e::Client = o;
            o.recv();
        }
        n.recv();
        n.send(&format!("(init (unum 0)(teamname {team}))(syn)"));
        a.send("(syn)");
        for o in &mut others {
            let o: &mut spark_e2e::Client = o;
            o.send("(syn)");
        }
        a.recv();
        for o in &mut others {
            let o: &mut spark_e2e::Client = o;
            o.recv();
        }
        let p = n.recv();
        let gs = p.game_state().unwrap();
        if team == "B" {
            assert_eq!((gs.unum, gs.team), (Some(1), Some(Side::Right)));
        } else {
            // Refused: no unum/team, but the agent keeps its robot and its perceptions, and
            // the perception says why (once).
            assert_eq!((gs.unum, gs.team), (None, None));
            assert_eq!(p.hinge_joints().count(), 22);
            let text = p.to_string();
            assert!(
                text.contains("(error (init) (message \"third team"),
                "{text}"
            );
        }
        others.push(n);
    }
    assert!(server.log().contains("third team"), "{}", server.log());
}

#[test]
fn out_of_range_unum_is_refused_with_an_error_in_the_next_perception() {
    let server = Server::start(SYNC);
    let (mut a, _) = handshake(&server, "rsg/agent/nao/nao.rsg", 12, "A");
    let p = a.recv();
    let gs = p.game_state().unwrap();
    assert_eq!((gs.unum, gs.team), (None, None));
    let text = p.to_string();
    assert!(
        text.contains("(error (init) (message \"uniform number 12"),
        "{text}"
    );
    // Reported once; a valid init afterwards registers.
    a.send("(init (unum 3)(teamname A))(syn)");
    let p = a.recv();
    assert!(!p.to_string().contains("(error"), "{p}");
    let gs = p.game_state().unwrap();
    assert_eq!((gs.unum, gs.team), (Some(3), Some(Side::Left)));
    assert!(server.log().contains("init refused"), "{}", server.log());
}

/// The first `n` agent messages (`C` lines) and perceptions (`P` lines) of a recording.
fn recorded_start(file: &str, n: usize) -> (Vec<String>, Vec<spark_protocol::agent::Perception>) {
    let text = std::fs::read_to_string(spark_e2e::trajectory(file)).expect("recording");
    let (mut commands, mut perceptions) = (Vec::new(), Vec::new());
    for line in text.lines() {
        match line.split_once('\t') {
            Some(("C", c)) if commands.len() < n => commands.push(c.to_owned()),
            Some(("P", p)) if perceptions.len() < n => perceptions
                .push(spark_protocol::agent::Perception::parse(p.as_bytes()).expect("perception")),
            _ => {}
        }
    }
    (commands, perceptions)
}

/// The walks' agent logs in as it did on SimSpark: `(scene ...)`, then `(init ...)` without
/// `(syn)`, then `(syn)`s. SimSpark answers because an agent counts as synced while fewer
/// than five perceptions were sent to it (facts §1.6); so does Spark-RS in sync mode, and the
/// init lands in the same cycle: its GS shows in the second perception with exact timing and
/// in the third with SimSpark's, as recorded. (Were the init not answered, the agent would
/// wait out the 30 s sync timeout and the test its 20 s receive timeout.)
#[test]
fn recorded_login_without_syn_is_answered() {
    for file in [
        "walk_t0.txt",
        "walk_t1.txt",
        "walk_t2.txt",
        "walk_t3.txt",
        "walk_t4.txt",
    ] {
        let (commands, recorded) = recorded_start(file, 5);
        assert!(commands[1].starts_with("(init") && !commands[1].contains("(syn)"));
        let recorded_at = recorded
            .iter()
            .position(|p| p.game_state().and_then(|g| g.unum).is_some())
            .expect("the recording's GS names the player");
        for (timing, shows_at) in [("exact", 1), ("simspark", 2)] {
            let server = Server::start(&[
                "--sync",
                "--no-real-time",
                "--timing",
                timing,
                "--sync-timeout",
                "30",
            ]);
            let mut a = server.agent();
            let mut got = Vec::new();
            for c in &commands {
                if !got.is_empty() || c.starts_with("(init") {
                    got.push(a.recv());
                }
                a.send(c);
            }
            got.push(a.recv());
            assert_eq!(got.len(), commands.len(), "{file} {timing}");
            for w in got.windows(2) {
                let (t0, t1) = (w[0].time().unwrap(), w[1].time().unwrap());
                assert!(
                    (t1 - t0 - 0.02).abs() < 1e-6,
                    "{file} {timing}: {t0} then {t1}"
                );
            }
            let at = got
                .iter()
                .position(|p| p.game_state().and_then(|g| g.unum).is_some());
            assert_eq!(at, Some(shows_at), "{file} {timing}: GS with the unum");
            assert_eq!(got[shows_at].game_state().unwrap().team, Some(Side::Left));
            if timing == "simspark" {
                assert_eq!(shows_at, recorded_at, "{file}: as on SimSpark");
            }
        }
    }
}
