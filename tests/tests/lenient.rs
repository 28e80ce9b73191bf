//! Commands SimSpark acts on although they are not written as the protocol says, over a real
//! socket: each has SimSpark's effect (the message is heard, the head moves, the robot is
//! beamed) and a warning in the log; what SimSpark ignores is ignored.

use spark_e2e::{Client, Server, agents, joint, mypos, step};
use spark_protocol::agent::Perception;

/// Messages heard in a perception.
fn heard(p: &Perception) -> Vec<String> {
    p.hear().map(|h| h.message.to_string()).collect()
}

/// Agent 0 sends `first` as a message of its own, then both step for `cycles` cycles; how
/// far joint `hj` of agent 0 moved, degrees.
fn moved(c: &mut [Client], first: &str, hj: &str, cycles: usize) -> f64 {
    let before = joint(&step(c, &[""])[0], hj);
    c[0].send(first);
    let mut last = step(c, &[]);
    for _ in 1..cycles {
        last = step(c, &[]);
    }
    joint(&last[0], hj) - before
}

#[test]
fn say_and_joint_commands_take_effect_as_on_simspark() {
    let mut server = Server::start(&["--train"]);
    let mut c = agents(&server, &[("Red", 1), ("Red", 2)]);

    // Extra words: SimSpark says the first one.
    let p = step(&mut c, &["(say Hello World!)"]);
    assert_eq!(heard(&p[1]), ["Hello"], "the teammate hears the first word");
    assert_eq!(heard(&p[0]), ["Hello"], "and the speaker its echo");
    // A quoted message is its content (after the listener's capacity recovers).
    step(&mut c, &[]);
    let p = step(&mut c, &["(say \"hi\")"]);
    assert_eq!(heard(&p[1]), ["hi"]);

    // A newer server's (he1 position speed kp kd torque): the first number is the speed.
    let d = moved(&mut c, "(he1 0.978 0.978 0.0 0.0 0.0)", "hj1", 10);
    assert!(
        (8.0..13.0).contains(&d),
        "he1 at 0.978 rad/s for 0.2 s moved {d:.2} deg"
    );
    // atof's 0: the head stops.
    let d = moved(&mut c, "(he1 abc)", "hj1", 5);
    assert!(d.abs() < 0.5, "(he1 abc) is 0 rad/s, moved {d:.2} deg");
    // NaN is -max speed and inf +max (7 deg a cycle), as SimSpark's clamp writes them.
    let d = moved(&mut c, "(he1 nan)", "hj1", 4);
    assert!(d < -20.0, "(he1 nan) moved {d:.2} deg");
    let d = moved(&mut c, "(he1 inf)", "hj1", 4);
    assert!(d > 20.0, "(he1 inf) moved {d:.2} deg");
    step(&mut c, &["(he1 0)"]);
    // Two numbers for a hinge joint: the first.
    let d = moved(&mut c, "(lae1 -1 5)", "laj1", 10);
    assert!((-13.0..-8.0).contains(&d), "(lae1 -1 5) moved {d:.2} deg");
    step(&mut c, &["(lae1 0)"]);
    // A broken message: the commands before the break act (a (syn) after the break would be
    // lost, on SimSpark too); a stray atom is skipped.
    let d = moved(&mut c, "(he2 1)(say (x", "hj2", 10);
    assert!(d > 8.0, "(he2 1) before the break moved {d:.2} deg");
    let d = moved(&mut c, "garbage(he2 -1)", "hj2", 10);
    assert!(d < -8.0, "(he2 -1) after a stray atom moved {d:.2} deg");
    // (syn 1) is (syn): the cycle goes on.
    c[0].send("(he2 0)(syn 1)");
    c[1].send("(syn)");
    let times: Vec<f64> = c.iter_mut().map(|a| a.recv().time().unwrap()).collect();
    assert_eq!(times[0], times[1]);

    // One warning each, the first five of the kind in full, the rest counted in the line
    // written when the server stops.
    server.monitor().send("(killsim)");
    assert!(server.wait_exit(std::time::Duration::from_secs(10)));
    let log = server.log();
    for line in [
        "say: 1 argument after the message ignored (`World!`...), as SimSpark reads it",
        "say: message in quotes read as its content",
        "(he1 ...): 5 numbers for a joint that takes 1",
        "he1: joint velocity `abc` read as 0 (C's atof)",
        "he1: joint velocity `nan` read as NaN",
        "malformed message",
        // (he1 inf), (lae1 -1 5), (syn 1)
        "agent command read as SimSpark reads it: 3 more like this",
    ] {
        assert!(log.contains(line), "log mentions {line:?}:\n{log}");
    }
    assert!(
        !log.contains("he1: joint velocity `inf`"),
        "counted, not shown"
    );
}

/// Connects, builds a robot with `scene`, inits it with `init` and returns the client and the
/// perception after the init.
fn one_agent(server: &Server, scene: &str, init: &str) -> (Client, Perception) {
    let mut a = server.agent();
    a.send(scene);
    a.recv();
    a.send(&format!("{init}(syn)"));
    let p = a.recv();
    (a, p)
}

#[test]
fn init_scene_and_beam_take_effect_as_on_simspark() {
    let server = Server::start(&["--train", "--ground-truth"]);
    // A quoted scene file and a fractional uniform number (truncated).
    let (mut a, p) = one_agent(
        &server,
        "(scene \"rsg/agent/nao/nao.rsg\")",
        "(init (unum 3.7)(teamname Red))",
    );
    assert_eq!(p.game_state().and_then(|g| g.unum), Some(3));
    // Extra numbers after the angle are ignored.
    a.send("(beam -3 1 20 7 8)(syn)");
    let at = mypos(&a.recv()).expect("ground truth");
    assert!(
        (at[0] + 3.0).abs() < 0.05 && (at[1] - 1.0).abs() < 0.05,
        "beamed to {at:?}"
    );
    // atof's 0 for y.
    a.send("(beam -4 abc 0)(syn)");
    let at = mypos(&a.recv()).expect("ground truth");
    assert!(
        (at[0] + 4.0).abs() < 0.05 && at[1].abs() < 0.05,
        "beamed to {at:?}"
    );
    // A NaN x: SimSpark ignores the beam, and so does Spark-RS.
    a.send("(beam nan -2 0)(syn)");
    let at = mypos(&a.recv()).expect("ground truth");
    assert!(
        (at[0] + 4.0).abs() < 0.05 && at[1].abs() < 0.05,
        "not moved: {at:?}"
    );
    drop(a);

    // Garbage is atof's 0: the server picks the lowest free number.
    let server = Server::start(&["--train"]);
    let (_b, p) = one_agent(
        &server,
        "(scene rsg/agent/nao/nao.rsg)",
        "(init (unum abc) (teamname Blue) extra)",
    );
    assert_eq!(p.game_state().and_then(|g| g.unum), Some(1));
    let log = server.log();
    assert!(log.contains("uniform number `abc` read as 0"), "{log}");
}
