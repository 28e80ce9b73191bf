//! say and hear through the real binary (§2.5, §3.5): labels, `self` echo, directions in the
//! listener's team frame, the 50 m range, one teammate and one opponent message every two
//! cycles, and illegal messages dropped with a log line.

use std::time::Duration;

use spark_e2e::{Client, Server, agents, step};
use spark_protocol::agent::{Hear, Perception, Speaker};

fn heard(p: &Perception) -> Vec<Hear> {
    p.hear().cloned().collect()
}

/// Red 1 at (0, 0), Red 2 at (3, 4), Blue 1 at (−4, −3), Blue 2 far away at (60, 0), all in
/// world coordinates; Red is the left team.
fn scene(server: &Server) -> Vec<Client> {
    let mut c = agents(server, &[("Red", 1), ("Red", 2), ("Blue", 1), ("Blue", 2)]);
    let mut m = server.monitor();
    // A game that is over: the referee leaves the robots where the trainer puts them (before
    // kick-off it would send each back into its own half) and the clock stands at 0.
    m.send("(playMode GameOver)");
    m.send(
        "(agent (team Left) (unum 1) (move 0 0 0.385 0))\
         (agent (team Left) (unum 2) (move 3 4 0.385 0))\
         (agent (team Right) (unum 1) (move -4 -3 0.385 0))\
         (agent (team Right) (unum 2) (move 60 0 0.385 0))",
    );
    std::thread::sleep(Duration::from_millis(200));
    for _ in 0..10 {
        step(&mut c, &[]);
    }
    c
}

fn direction(h: &Hear) -> f64 {
    match h.speaker {
        Speaker::Direction(d) => d,
        Speaker::Myself => panic!("expected a direction, got self: {h:?}"),
    }
}

#[test]
fn heard_by_all_in_range_with_team_frame_directions() {
    let server = Server::start(&["--train"]);
    let mut c = scene(&server);
    let p = step(&mut c, &["(say hello)"]);
    // hear comes right after time and GS.
    assert!(matches!(
        p[0].percepts.get(2),
        Some(spark_protocol::agent::Percept::Hear(_))
    ));
    let own = heard(&p[0]);
    assert_eq!(own.len(), 1, "{own:?}");
    assert_eq!(own[0].speaker, Speaker::Myself);
    assert_eq!(
        (own[0].team.as_deref(), own[0].message.as_str()),
        (Some("Red"), "hello")
    );
    assert_eq!(own[0].time, 0.0, "game time before kick-off");
    // Teammate at (3, 4): the speaker is at (−3, −4) from it, left frame = world.
    let mate = heard(&p[1]);
    assert_eq!(mate.len(), 1, "{mate:?}");
    assert_eq!(mate[0].team.as_deref(), Some("Red"));
    let want = (-4.0f64).atan2(-3.0).to_degrees();
    assert!(
        (direction(&mate[0]) - want).abs() < 0.5,
        "{:?} vs {want}",
        mate[0]
    );
    // Opponent at (−4, −3): the speaker is at (4, 3) in the world, (−4, −3) in its frame.
    let opp = heard(&p[2]);
    assert_eq!(opp.len(), 1, "{opp:?}");
    assert_eq!(opp[0].team.as_deref(), Some("Red"));
    let want = (-3.0f64).atan2(-4.0).to_degrees();
    assert!(
        (direction(&opp[0]) - want).abs() < 0.5,
        "{:?} vs {want}",
        opp[0]
    );
    // 60 m away: out of the 50 m range.
    assert!(heard(&p[3]).is_empty(), "{:?}", heard(&p[3]));
    // Nothing is heard again the next cycle.
    let p = step(&mut c, &[]);
    assert!(p.iter().all(|p| heard(p).is_empty()));
    // The far robot only hears itself.
    let p = step(&mut c, &["", "", "", "(say far)"]);
    assert_eq!(heard(&p[3]).len(), 1);
    assert_eq!(heard(&p[3])[0].speaker, Speaker::Myself);
    assert!(p[..3].iter().all(|p| heard(p).is_empty()));
}

#[test]
fn one_teammate_and_one_opponent_message_every_two_cycles() {
    let server = Server::start(&["--train"]);
    let mut c = scene(&server);
    let mut log: Vec<Vec<Vec<String>>> = Vec::new();
    for k in 0..6 {
        let (a, b, o) = (
            format!("(say r1m{k})"),
            format!("(say r2m{k})"),
            format!("(say b1m{k})"),
        );
        let p = step(&mut c, &[&a, &b, &o]);
        log.push(
            p.iter()
                .map(|p| {
                    heard(p)
                        .iter()
                        .map(|h| match h.speaker {
                            Speaker::Myself => format!("self:{}", h.message),
                            Speaker::Direction(_) => h.message.to_string(),
                        })
                        .collect()
                })
                .collect(),
        );
    }
    for (k, cycle) in log.iter().enumerate() {
        let even = k % 2 == 0;
        // Red 1: its echo always; Red 2 (teammate) and Blue 1 (opponent) every other cycle.
        let mut want = vec![format!("self:r1m{k}")];
        if even {
            want.extend([format!("r2m{k}"), format!("b1m{k}")]);
        }
        assert_eq!(cycle[0], want, "cycle {k}, Red 1");
        // Blue 1 hears two opponents speak; the first accepted (Red 1) wins.
        let mut want = vec![format!("self:b1m{k}")];
        if even {
            want.push(format!("r1m{k}"));
        }
        assert_eq!(cycle[2], want, "cycle {k}, Blue 1");
        // Blue 2 is out of range of everybody.
        assert!(cycle[3].is_empty(), "cycle {k}: {:?}", cycle[3]);
    }
}

#[test]
fn illegal_messages_are_dropped_with_a_log_line() {
    let server = Server::start(&["--train"]);
    let mut c = scene(&server);
    for bad in ["(say caf\u{e9})", "(say 123456789012345678901)"] {
        let p = step(&mut c, &[bad]);
        for (i, p) in p.iter().enumerate() {
            assert!(heard(p).is_empty(), "{bad}: agent {i} heard {:?}", heard(p));
        }
    }
    // The longest legal message, with the odd characters SimSpark allows.
    let p = step(
        &mut c,
        &["(say 12345678901234567890)", "(say !#$%&'*+,-./:;<=>?@)"],
    );
    assert_eq!(heard(&p[0]).len(), 2, "{:?}", heard(&p[0]));
    assert!(
        heard(&p[1])
            .iter()
            .any(|h| h.message == "12345678901234567890")
    );
    std::thread::sleep(Duration::from_millis(200));
    let log = server.log();
    assert!(log.contains("illegal character"), "{log}");
    assert!(log.contains("21 characters"), "{log}");
}
