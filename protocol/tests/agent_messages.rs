//! Agent commands and perceptions: each kind parses to the right value, bad input gives a
//! located error and leaves the other commands of a message intact, and generated messages
//! survive a round trip.

use proptest::prelude::*;
use smol_str::SmolStr;
use spark_protocol::agent::{
    Command, ForceResistance, GameState, Hear, HingeJoint, Percept, Perception, Polar, Seen,
    SeenPlayer, Side, Speaker, UniversalJoint, Vector3Sensor, Vision,
};
use spark_protocol::{Document, ErrorKind, ParseError, PlayMode};

fn commands(text: &str) -> Vec<Result<Command, ParseError>> {
    Command::parse_message(text.as_bytes()).expect("well-formed s-expressions")
}

#[test]
fn every_command_kind_parses() {
    let got: Vec<Command> = commands(
        "(scene rsg/agent/nao/nao_hetero.rsg 4)(init (unum 7)(teamname UTAustinVilla))\
         (beam -5 0.5 90)(he1 -1.25)(lae3 0)(uj1 0.5 -0.5)(say go5)(syn)(pass)",
    )
    .into_iter()
    .collect::<Result<_, _>>()
    .unwrap();
    assert_eq!(
        got,
        [
            Command::Scene {
                path: "rsg/agent/nao/nao_hetero.rsg".into(),
                params: vec!["4".into()]
            },
            Command::Init {
                unum: Some(7),
                team: Some("UTAustinVilla".into())
            },
            Command::Beam {
                x: -5.0,
                y: 0.5,
                rot: 90.0
            },
            Command::Hinge {
                name: "he1".into(),
                velocity: -1.25
            },
            Command::Hinge {
                name: "lae3".into(),
                velocity: 0.0
            },
            Command::Universal {
                name: "uj1".into(),
                velocities: [0.5, -0.5]
            },
            Command::Say("go5".into()),
            Command::Syn,
            Command::Pass,
        ]
    );
    assert_eq!(got[0].robot_type(), Some(4));
    let plain = commands("(scene rsg/agent/nao/nao.rsg)");
    assert_eq!(plain[0].as_ref().unwrap().robot_type(), Some(0));
    // init's parts may come in any order, with or without spaces, or be missing.
    assert_eq!(
        commands("(init (teamname A) (unum 0))")[0],
        Ok(Command::Init {
            unum: Some(0),
            team: Some("A".into())
        })
    );
    assert_eq!(
        commands("(init)")[0],
        Ok(Command::Init {
            unum: None,
            team: None
        })
    );
}

#[test]
fn commands_simspark_drops_are_located_errors_and_spare_their_neighbours() {
    // A list where a value belongs, a missing value, a uniform number C cannot convert.
    let results = commands(
        "(he1 (1))(syn)(beam 1 (2) 0)(beam 1 2)(init (unum nan))(say)(say (hi))(scene)(syn)",
    );
    let err = |i: usize| results[i].clone().unwrap_err();
    // Not a joint command at all: kept whole for the server to name in its log.
    assert!(matches!(results[0], Ok(Command::Unknown(_))));
    assert_eq!(results[1], Ok(Command::Syn));
    assert_eq!(
        err(2),
        ParseError::new(
            22,
            ErrorKind::Expected {
                expected: "beam y",
                found: spark_protocol::Found::new("(2)")
            }
        )
    );
    assert!(matches!(err(3).kind, ErrorKind::Missing("beam angle")));
    assert!(matches!(
        err(4).kind,
        ErrorKind::OutOfRange {
            what: "uniform number",
            ..
        }
    ));
    assert!(matches!(err(5).kind, ErrorKind::Missing("message")));
    assert!(matches!(err(6).kind, ErrorKind::Expected { .. }));
    assert!(matches!(err(7).kind, ErrorKind::Missing("scene file")));
    assert_eq!(results[8], Ok(Command::Syn));
    // A stray atom is an error of its own; the commands around it stand.
    let stray = commands("(syn)garbage(syn)");
    assert!(matches!(&stray[1], Err(e) if e.offset == 5));
    assert_eq!(
        (&stray[0], &stray[2]),
        (&Ok(Command::Syn), &Ok(Command::Syn))
    );
    // parse_message fails a broken s-expression whole, at the unclosed list
    // (read_message keeps what comes before it: tests/agent_lenient.rs).
    let broken = Command::parse_message(b"(syn)(say (bad)(syn)").unwrap_err();
    assert_eq!(broken, ParseError::new(5, ErrorKind::Unclosed));
    let garbage = Command::parse_message(b"(say \xc3\x28)").unwrap_err();
    assert_eq!(garbage, ParseError::new(5, ErrorKind::InvalidUtf8));
}

#[test]
fn bad_perceptions_are_located_errors() {
    let cases: [(&str, usize); 6] = [
        ("(See (P (id 1)))", 5),
        ("(time (now 1.00))(HJ (n hj1) (ax abc))", 33),
        ("(GS (t 0.00) (pm Foo))", 17),
        ("(GYR (n torso) (rt 1 2))", 22),
        ("(FRP (n lf) (c 0 0 0))", 0),
        ("(hear 1 2)", 0),
    ];
    for (text, offset) in cases {
        let err = Perception::parse(text.as_bytes()).unwrap_err();
        assert_eq!(err.offset, offset, "{text}: {err}");
    }
    // A field order SimSpark never writes is still read.
    let p = Perception::parse(b"(HJ (ax 1.50) (n hj1))").unwrap();
    assert_eq!(p.joint_angle("hj1"), Some(1.5));
    let err = Perception::parse(b"(time (now 1.00)").unwrap_err();
    assert_eq!(err, ParseError::new(0, ErrorKind::Unclosed));
}

#[test]
fn perception_accessors() {
    let text = "(time (now 45.28))(GS (unum 7) (team right) (sl 0) (sr 1) (t 12.40) (pm PlayOn))\
                (hear Blue 12.40 -32.57 go5)(hear Red 12.40 self hi)(GYR (n torso) (rt 0.52 -1.03 0.10))\
                (ACC (n torso) (a 0.11 -0.24 9.80))(HJ (n hj1) (ax 0.00))(See (F1R (pol 14.02 31.22 -2.10)) \
                (B (pol 2.31 -4.97 -12.85)) (P (team Blue) (id 4) (head (pol 5.12 10.33 1.20))) \
                (L (pol 3.10 -59.99 -9.75) (pol 6.42 21.07 -4.70)) (mypos 1.00 2.00 0.50) (myorien 90.00))\
                (FRP (n rf) (c 0.00 -0.01 -0.01) (f 0.05 -0.12 22.61))(UJ (n uj1) (ax1 1.00) (ax2 -2.00))";
    let p = Perception::parse(text.as_bytes()).unwrap();
    assert_eq!(p.to_string(), text);
    let gs = p.game_state().unwrap();
    assert_eq!(gs.team, Some(Side::Right));
    assert_eq!(gs.play_mode, Some(PlayMode::PlayOn));
    let hear: Vec<_> = p.hear().collect();
    assert_eq!(hear[0].speaker, Speaker::Direction(-32.57));
    assert_eq!(hear[1].speaker, Speaker::Myself);
    assert_eq!(p.gyro().unwrap().value, [0.52, -1.03, 0.10]);
    assert_eq!(p.accelerometer().unwrap().value[2], 9.80);
    let v = p.vision().unwrap();
    assert_eq!(v.object("B").unwrap().horizontal, -4.97);
    assert_eq!(v.players().next().unwrap().parts[0].0, "head");
    assert!(v.items.contains(&Seen::MyPos([1.0, 2.0, 0.5])));
    assert!(v.items.contains(&Seen::MyOrien(90.0)));
    assert_eq!(p.force_resistances().next().unwrap().force[2], 22.61);
}

fn two_decimals() -> impl Strategy<Value = f64> {
    (-99_999i64..99_999).prop_map(|k| k as f64 / 100.0)
}

fn name() -> impl Strategy<Value = SmolStr> {
    "[a-zA-Z][a-zA-Z0-9_]{0,10}".prop_map(SmolStr::from)
}

fn polar() -> impl Strategy<Value = Polar> {
    (two_decimals(), two_decimals(), two_decimals()).prop_map(|(distance, horizontal, vertical)| {
        Polar {
            distance,
            horizontal,
            vertical,
        }
    })
}

fn seen() -> impl Strategy<Value = Seen> {
    prop_oneof![
        (
            name().prop_filter("not a reserved vision name", |n| {
                !["P", "L", "mypos", "myorien", "myorn", "ballpos"].contains(&n.as_str())
            }),
            polar()
        )
            .prop_map(|(name, pol)| Seen::Object { name, pol }),
        (
            name(),
            0i64..12,
            prop::collection::vec(
                (
                    prop::sample::select(vec!["head", "rlowerarm", "llowerarm", "rfoot", "lfoot"])
                        .prop_map(SmolStr::from),
                    polar()
                ),
                0..5
            )
        )
            .prop_map(|(team, id, parts)| Seen::Player(SeenPlayer { team, id, parts })),
        (polar(), polar()).prop_map(|(a, b)| Seen::Line(a, b)),
        [two_decimals(), two_decimals(), two_decimals()].prop_map(Seen::MyPos),
        two_decimals().prop_map(Seen::MyOrien),
    ]
}

fn percept() -> impl Strategy<Value = Percept> {
    let v3 = || [two_decimals(), two_decimals(), two_decimals()];
    prop_oneof![
        two_decimals().prop_map(Percept::Time),
        (
            prop::option::of(0i64..12),
            prop::option::of(prop::sample::select(vec![Side::Left, Side::Right])),
            prop::option::of(0i64..20),
            prop::option::of(0i64..20),
            prop::option::of(two_decimals()),
            prop::option::of(prop::sample::select(PlayMode::ALL.to_vec())),
        )
            .prop_map(|(unum, team, score_left, score_right, time, play_mode)| {
                Percept::GameState(GameState {
                    unum,
                    team,
                    score_left,
                    score_right,
                    time,
                    play_mode,
                })
            }),
        (
            prop::option::of(name()),
            two_decimals(),
            prop::option::of(two_decimals()),
            "[!#-'*-~]{1,20}"
        )
            .prop_map(|(team, time, dir, message)| Percept::Hear(Hear {
                team,
                time,
                speaker: dir.map_or(Speaker::Myself, Speaker::Direction),
                message: message.into(),
            })),
        (name(), v3()).prop_map(|(name, value)| Percept::Gyro(Vector3Sensor { name, value })),
        (name(), v3())
            .prop_map(|(name, value)| Percept::Accelerometer(Vector3Sensor { name, value })),
        (name(), two_decimals())
            .prop_map(|(name, angle)| Percept::HingeJoint(HingeJoint { name, angle })),
        (name(), two_decimals(), two_decimals()).prop_map(|(name, angle1, angle2)| {
            Percept::UniversalJoint(UniversalJoint {
                name,
                angle1,
                angle2,
            })
        }),
        (name(), v3(), v3()).prop_map(|(name, point, force)| {
            Percept::ForceResistance(ForceResistance { name, point, force })
        }),
        prop::collection::vec(seen(), 0..12).prop_map(|items| Percept::Vision(Vision { items })),
    ]
}

fn command() -> impl Strategy<Value = Command> {
    // Numbers an agent could mean: finite, within a C float (beyond it SimSpark's float is
    // infinite, and so is the value read).
    let finite = || any::<f64>().prop_filter("finite", |v| v.is_finite() && v.abs() < 1e38);
    prop_oneof![
        (name(), prop::collection::vec("[0-9]", 0..2)).prop_map(|(path, params)| {
            Command::Scene {
                path,
                params: params.into_iter().map(SmolStr::from).collect(),
            }
        }),
        (prop::option::of(-20i64..20), prop::option::of(name()))
            .prop_map(|(unum, team)| Command::Init { unum, team }),
        (finite(), finite(), finite()).prop_map(|(x, y, rot)| Command::Beam { x, y, rot }),
        (name(), finite()).prop_map(|(name, velocity)| Command::Hinge { name, velocity }),
        (name(), finite(), finite()).prop_map(|(name, a, b)| Command::Universal {
            name,
            velocities: [a, b]
        }),
        (name(), prop::collection::vec(finite(), 3..6))
            .prop_map(|(name, values)| Command::Joint { name, values }),
        "[!#-'*-~]{1,20}".prop_map(|m| Command::Say(m.into())),
        Just(Command::Syn),
        Just(Command::Pass),
    ]
    .prop_filter("keywords are not joint names", |c| match c {
        Command::Hinge { name, .. }
        | Command::Universal { name, .. }
        | Command::Joint { name, .. } => {
            !["scene", "init", "beam", "say", "syn", "pass"].contains(&name.as_str())
        }
        _ => true,
    })
}

proptest! {
    #[test]
    fn perceptions_round_trip(percepts in prop::collection::vec(percept(), 0..30)) {
        let p = Perception { percepts };
        let text = p.to_string();
        let back = Perception::parse(text.as_bytes()).unwrap();
        prop_assert_eq!(&back, &p);
        prop_assert_eq!(back.to_string(), text);
    }

    #[test]
    fn fast_path_agrees_with_the_general_decoder(percepts in prop::collection::vec(percept(), 0..30)) {
        let text = Perception { percepts }.to_string();
        let general = Perception::from_document(&Document::parse(&text).unwrap()).unwrap();
        prop_assert_eq!(Perception::parse(text.as_bytes()).unwrap(), general);
        // Other whitespace and a reordered field take the general path and decode the same.
        let spaced = text.replace(") (", ")\n  (").replace("(n ", "(n\t");
        prop_assert_eq!(Perception::parse(spaced.as_bytes()).unwrap().to_string(), text);
    }

    #[test]
    fn commands_round_trip_exactly(cs in prop::collection::vec(command(), 0..20)) {
        let mut text = String::new();
        Command::write_message(&cs, &mut text);
        let back: Vec<Command> = Command::parse_message(text.as_bytes())
            .unwrap()
            .into_iter()
            .collect::<Result<_, _>>()
            .unwrap();
        prop_assert_eq!(back, cs);
    }

    #[test]
    fn arbitrary_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..300)) {
        let _ = Perception::parse(&bytes);
        if let Ok(results) = Command::parse_message(&bytes) {
            for r in results {
                if let Err(e) = r {
                    prop_assert!(e.offset <= bytes.len());
                }
            }
        }
    }
}
