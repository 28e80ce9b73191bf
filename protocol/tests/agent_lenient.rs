//! Agent commands SimSpark acts on although they are not written as the protocol says: each
//! reads to the command SimSpark carries out, with a note of what was forgiven.

use spark_protocol::agent::{Command, Forgiven, Read};

/// The single command of `text`, read.
fn one(text: &str) -> Read {
    let m = Command::read_message(text.as_bytes());
    assert_eq!(m.broken, None, "{text}");
    assert_eq!(m.commands.len(), 1, "{text}");
    m.commands[0].clone().expect("SimSpark acts on it")
}

fn command(text: &str) -> Command {
    one(text).command
}

#[test]
fn extra_arguments_are_ignored_after_what_the_effector_reads() {
    let say = one("(say Hello World!)");
    assert_eq!(say.command, Command::Say("Hello".into()));
    assert!(
        matches!(&say.forgiven[..], [Forgiven::Extra { count: 1, first, .. }] if first.as_str() == "World!"),
        "{:?}",
        say.forgiven
    );
    assert_eq!(
        say.notes().to_string(),
        "1 argument after the message ignored (`World!`...)"
    );
    assert_eq!(
        command("(beam -3 1 20 7 8)"),
        Command::Beam {
            x: -3.0,
            y: 1.0,
            rot: 20.0
        }
    );
    assert_eq!(command("(syn 1)"), Command::Syn);
    assert_eq!(command("(pass now)"), Command::Pass);
    // A newer server's (name position speed kp kd torque): every number kept for the server,
    // whose hinge effector takes the first (nothing forgiven in the reading itself).
    let he1 = one("(he1 0.978 0.978 0.0 0.0 0.0)");
    assert_eq!(
        he1.command,
        Command::Joint {
            name: "he1".into(),
            values: vec![0.978, 0.978, 0.0, 0.0, 0.0]
        }
    );
    assert!(he1.forgiven.is_empty());
    // Numbers up to the first list; the list and after ignored.
    let h = one("(he1 1.5 (x) 2)");
    assert_eq!(
        h.command,
        Command::Hinge {
            name: "he1".into(),
            velocity: 1.5
        }
    );
    assert!(matches!(
        &h.forgiven[..],
        [Forgiven::Extra { count: 2, .. }]
    ));
    assert!(one("(he1 1)").forgiven.is_empty(), "the protocol form");
    // No number first: not a joint command, nothing forgiven (the server names it unknown).
    let none = one("(he1 (1) 2)");
    assert!(matches!(none.command, Command::Unknown(_)) && none.forgiven.is_empty());
}

#[test]
fn numbers_are_read_as_c_atof_reads_them() {
    let velocity = |text: &str| match command(&format!("(lle3 {text})")) {
        Command::Hinge { velocity, .. } => velocity,
        other => panic!("{other:?}"),
    };
    assert_eq!(velocity("abc"), 0.0);
    assert_eq!(velocity("1.5rad"), 1.5);
    assert_eq!(velocity("0x10"), 16.0);
    assert_eq!(velocity("\"2.5\""), 2.5);
    assert!(velocity("nan").is_nan());
    assert_eq!(velocity("-inf"), f64::NEG_INFINITY);
    // Kept in a C float by SimSpark: beyond its range the value is infinite.
    assert_eq!(velocity("1e39"), f64::INFINITY);
    let r = one("(lle3 abc)");
    assert_eq!(
        r.notes().to_string(),
        "joint velocity `abc` read as 0 (C's atof)"
    );
    assert!(one("(lle3 -1.25)").forgiven.is_empty());
    // Beam keeps NaN and infinity for the server to judge as SimSpark does.
    match command("(beam nan 1 inf)") {
        Command::Beam { x, y, rot } => assert!(x.is_nan() && y == 1.0 && rot.is_infinite()),
        other => panic!("{other:?}"),
    }
}

#[test]
fn init_finds_its_parts_as_simspark_does() {
    let init = |text: &str| command(text);
    assert_eq!(
        init("(init (unum 3.7)(teamname A))"),
        Command::Init {
            unum: Some(3),
            team: Some("A".into())
        }
    );
    let r = one("(init (unum 3.7)(teamname A))");
    assert!(matches!(
        &r.forgiven[..],
        [Forgiven::Truncated { read: 3, .. }]
    ));
    assert_eq!(
        init("(init (unum -0.5) (teamname A B))"),
        Command::Init {
            unum: Some(0),
            team: Some("A".into())
        }
    );
    // Garbage is 0 (the server picks); the first (unum ..) counts; atoms are skipped.
    assert_eq!(
        init("(init junk (unum abc)(unum 5)(teamname \"Red\"))"),
        Command::Init {
            unum: Some(0),
            team: Some("Red".into())
        }
    );
    // A part without a plain value is missing.
    assert_eq!(
        init("(init (unum)(teamname (A)))"),
        Command::Init {
            unum: None,
            team: None
        }
    );
    assert!(
        one("(init (unum 7)(teamname UTAustinVilla))")
            .forgiven
            .is_empty()
    );
}

#[test]
fn quoted_words_are_read_as_their_content() {
    let r = one("(scene \"rsg/agent/nao/nao_hetero.rsg\" \"2\")");
    assert_eq!(
        r.command,
        Command::Scene {
            path: "rsg/agent/nao/nao_hetero.rsg".into(),
            params: vec!["2".into()]
        }
    );
    assert_eq!(r.forgiven.len(), 2);
    assert_eq!(command("(say \"hi\")"), Command::Say("hi".into()));
}

#[test]
fn a_broken_message_keeps_the_commands_before_the_break() {
    for (text, before, at) in [
        ("(syn)(he1 1)(say (bad)(syn)", 2, 12),
        ("(he1 1))(he2 2)", 1, 7),
        ("(he1 1)(say \"open", 1, 7),
        ("(syn)(say \u{e9}(", 1, 5),
    ] {
        let m = Command::read_message(text.as_bytes());
        assert_eq!(m.commands.len(), before, "{text}");
        assert!(m.commands.iter().all(Result::is_ok), "{text}");
        let broken = m.broken.unwrap_or_else(|| panic!("{text} is broken"));
        assert!(broken.offset >= at, "{text}: {broken}");
    }
    let bytes = b"(syn)(say \xc3\x28)";
    let m = Command::read_message(bytes);
    assert_eq!(m.commands, vec![Ok(one("(syn)"))]);
    assert!(m.broken.is_some());
}
