//! Trainer commands (§6.2): each form parses to the right value and writes back, bad input
//! gives a located error, and generated commands survive a round trip.

use proptest::prelude::*;
use spark_protocol::error::ErrorKind;
use spark_protocol::trainer::{
    AgentCommand, AgentMove, Selection, Target, Team, TrainerCommand, parse_commands,
    write_commands,
};
use spark_protocol::{PlayMode, Sexp};

/// Every command form in canonical layout, with its value.
fn canonical() -> Vec<(&'static str, TrainerCommand)> {
    use TrainerCommand as C;
    vec![
        ("(kickOff Left)", C::KickOff(Team::Left)),
        ("(kickOff Right)", C::KickOff(Team::Right)),
        ("(kickOff None)", C::KickOff(Team::None)),
        ("(playMode PlayOn)", C::PlayMode(PlayMode::PlayOn)),
        (
            "(playMode direct_free_kick_right)",
            C::PlayMode(PlayMode::DirectFreeKickRight),
        ),
        ("(dropBall)", C::DropBall),
        (
            "(ball (pos 1.5 -2 0.042) (vel 0 0 3))",
            C::Ball {
                pos: Some([1.5, -2.0, 0.042]),
                vel: Some([0.0, 0.0, 3.0]),
            },
        ),
        (
            "(ball (pos 0 0 0.1))",
            C::Ball {
                pos: Some([0.0, 0.0, 0.1]),
                vel: None,
            },
        ),
        (
            "(ball (vel -1 0 0))",
            C::Ball {
                pos: None,
                vel: Some([-1.0, 0.0, 0.0]),
            },
        ),
        (
            "(ball)",
            C::Ball {
                pos: None,
                vel: None,
            },
        ),
        (
            "(agent (team Left) (unum 3) (pos -3 1 0.35))",
            C::Agent(AgentCommand {
                target: Target::player(Team::Left, 3),
                pos: Some([-3.0, 1.0, 0.35]),
                ..AgentCommand::default()
            }),
        ),
        (
            "(agent (team Right) (unum 11) (move 14 0 0.4 -90))",
            C::Agent(AgentCommand {
                target: Target::player(Team::Right, 11),
                move_to: Some(AgentMove {
                    pos: [14.0, 0.0, 0.4],
                    rot: -90.0,
                }),
                ..AgentCommand::default()
            }),
        ),
        (
            "(agent (team Left) (unum 1) (battery 100))",
            C::Agent(AgentCommand {
                target: Target::player(Team::Left, 1),
                battery: Some(100.0),
                ..AgentCommand::default()
            }),
        ),
        (
            "(agent (team Left) (unum 1) (temperature 40.5))",
            C::Agent(AgentCommand {
                target: Target::player(Team::Left, 1),
                temperature: Some(40.5),
                ..AgentCommand::default()
            }),
        ),
        (
            "(agent (pos 1 2 3))",
            C::Agent(AgentCommand {
                pos: Some([1.0, 2.0, 3.0]),
                ..AgentCommand::default()
            }),
        ),
        (
            "(agent (unum 4) (pos 1 2 3))",
            C::Agent(AgentCommand {
                target: Target {
                    team: None,
                    unum: Some(4),
                },
                pos: Some([1.0, 2.0, 3.0]),
                ..AgentCommand::default()
            }),
        ),
        (
            "(select (team Right) (unum 2))",
            C::Select(Selection::Player {
                team: Team::Right,
                unum: 2,
            }),
        ),
        ("(select)", C::Select(Selection::Next)),
        ("(select (unum -1))", C::Select(Selection::Clear)),
        (
            "(kill (team Left) (unum 9))",
            C::Kill(Target::player(Team::Left, 9)),
        ),
        ("(kill)", C::Kill(Target::SELECTED)),
        (
            "(repos (team Right) (unum 5))",
            C::Repos(Target::player(Team::Right, 5)),
        ),
        ("(repos)", C::Repos(Target::SELECTED)),
        ("(time 120.5)", C::Time(120.5)),
        ("(time 0)", C::Time(0.0)),
        (
            "(score (left 2) (right 1))",
            C::Score {
                left: Some(2),
                right: Some(1),
            },
        ),
        (
            "(score (right 3))",
            C::Score {
                left: None,
                right: Some(3),
            },
        ),
        ("(reqfullstate)", C::RequestFullState),
        ("(killsim)", C::KillSim),
        ("(getAck)", C::GetAck),
        ("(init)", C::Init),
        (
            "(teleport (team Left) (unum 1) (he1 30))",
            C::Unknown(
                Sexp::parse_message("(teleport (team Left) (unum 1) (he1 30))").unwrap()[0].clone(),
            ),
        ),
    ]
}

#[test]
fn every_command_parses_and_writes_back() {
    for (text, value) in canonical() {
        let parsed = TrainerCommand::parse(text).unwrap_or_else(|e| panic!("{text}: {e}"));
        assert_eq!(parsed, value, "{text}");
        assert_eq!(parsed.to_string(), text);
    }
}

#[test]
fn a_whole_message_of_commands() {
    let all = canonical();
    let text: String = all.iter().map(|(t, _)| *t).collect();
    let parsed: Vec<TrainerCommand> = parse_commands(&text)
        .unwrap()
        .into_iter()
        .map(Result::unwrap)
        .collect();
    assert_eq!(parsed.len(), all.len());
    let mut out = String::new();
    write_commands(&mut out, &parsed);
    assert_eq!(out, text);
}

#[test]
fn other_spellings_read_the_same() {
    let cases = [
        (
            " ( agent  (unum 3.0)\n(pos -3 1 .35) (team Left) ) ",
            "(agent (team Left) (unum 3) (pos -3 1 0.35))",
        ),
        (
            "(ball (vel 0 0 3) (pos 1.50 -2 4.2e-2))",
            "(ball (pos 1.5 -2 0.042) (vel 0 0 3))",
        ),
        ("(score (right 1) (left 2))", "(score (left 2) (right 1))"),
        ("(time +7)", "(time 7)"),
    ];
    for (text, canonical) in cases {
        let parsed = TrainerCommand::parse(text).unwrap_or_else(|e| panic!("{text}: {e}"));
        assert_eq!(parsed.to_string(), canonical);
    }
}

#[test]
fn bad_commands_give_located_errors() {
    // (input, offset, a word the message must contain)
    let cases: [(&str, usize, &str); 19] = [
        ("(kickOff)", 8, "missing"),
        ("(kickOff left)", 9, "team"),
        ("(kickOff Left Right)", 14, "end of list"),
        ("(playMode Playon)", 10, "play mode"),
        ("(dropBall now)", 10, "end of list"),
        ("(ball (pos 1 2))", 14, "ball pos z"),
        ("(ball (pos nan 0 0))", 11, "ball pos x"),
        ("(ball (vel 0 inf 0))", 13, "ball vel y"),
        ("(ball (pos 1 2 3) (pos 1 2 3))", 18, "at most once"),
        ("(ball (spin 1 2 3))", 6, "parameter"),
        (
            "(agent (team Left) (unum 1) (pos 0 -infinity 0))",
            35,
            "agent pos y",
        ),
        (
            "(agent (team Left) (unum 1) (move 0 0 0 NaN))",
            40,
            "rotation",
        ),
        (
            "(agent (team Left) (unum 1.5) (pos 0 0 0))",
            25,
            "uniform number",
        ),
        ("(agent (team Left) (unum 1) (battery x))", 37, "battery"),
        ("(select (team Left))", 0, "unum"),
        ("(time -1)", 6, "time"),
        ("(time 1e999)", 6, "time"),
        ("(score (left -1))", 13, "left score"),
        ("(reqfullstate 1)", 14, "end of list"),
    ];
    for (text, offset, word) in cases {
        let err = TrainerCommand::parse(text).unwrap_err();
        assert_eq!(err.offset, offset, "{text}: {err}");
        assert!(err.to_string().contains(word), "{text}: {err}");
    }
    // Not a command at all.
    let results = parse_commands("x((a) b)(\"q\")").unwrap();
    assert_eq!(results.len(), 3);
    for (r, offset) in results.iter().zip([0, 1, 8]) {
        let err = r.as_ref().unwrap_err();
        assert_eq!(err.offset, offset);
        assert!(matches!(err.kind, ErrorKind::Expected { .. }));
    }
    // Broken s-expressions lose the message.
    assert_eq!(
        parse_commands("(ball (pos 1 2 3)").unwrap_err().kind,
        ErrorKind::Unclosed
    );
}

#[test]
fn one_bad_command_does_not_lose_the_others() {
    let results = parse_commands("(kickOff Left)(ball (pos 1 nan 0))(dropBall)").unwrap();
    assert_eq!(results[0], Ok(TrainerCommand::KickOff(Team::Left)));
    assert!(results[1].is_err());
    assert_eq!(results[2], Ok(TrainerCommand::DropBall));
}

fn finite() -> impl Strategy<Value = f64> {
    prop_oneof![
        -100.0..100.0f64,
        (-10_000i64..10_000).prop_map(|k| k as f64 / 100.0),
        any::<f64>().prop_filter("finite", |v| v.is_finite()),
        Just(-0.0),
    ]
}

fn vec3() -> impl Strategy<Value = [f64; 3]> {
    [finite(), finite(), finite()]
}

fn team() -> impl Strategy<Value = Team> {
    prop_oneof![Just(Team::None), Just(Team::Left), Just(Team::Right)]
}

fn target() -> impl Strategy<Value = Target> {
    (
        proptest::option::of(team()),
        proptest::option::of(-1i64..20),
    )
        .prop_map(|(team, unum)| Target { team, unum })
}

fn command() -> impl Strategy<Value = TrainerCommand> {
    use TrainerCommand as C;
    prop_oneof![
        team().prop_map(C::KickOff),
        proptest::sample::select(PlayMode::ALL.to_vec()).prop_map(C::PlayMode),
        Just(C::DropBall),
        (proptest::option::of(vec3()), proptest::option::of(vec3()))
            .prop_map(|(pos, vel)| C::Ball { pos, vel }),
        (
            target(),
            proptest::option::of(vec3()),
            proptest::option::of((vec3(), finite())),
            proptest::option::of(finite()),
            proptest::option::of(finite()),
        )
            .prop_map(|(target, pos, mv, battery, temperature)| {
                C::Agent(AgentCommand {
                    target,
                    pos,
                    move_to: mv.map(|(pos, rot)| AgentMove { pos, rot }),
                    battery,
                    temperature,
                })
            }),
        prop_oneof![
            Just(Selection::Next),
            Just(Selection::Clear),
            (team(), 0i64..12).prop_map(|(team, unum)| Selection::Player { team, unum }),
        ]
        .prop_map(C::Select),
        target().prop_map(C::Kill),
        target().prop_map(C::Repos),
        finite().prop_map(|t| C::Time(t.abs())),
        (
            proptest::option::of(0i64..100),
            proptest::option::of(0i64..100)
        )
            .prop_map(|(left, right)| C::Score { left, right }),
        Just(C::RequestFullState),
        Just(C::KillSim),
        Just(C::GetAck),
        Just(C::Init),
        "[a-z][a-zA-Z]{0,8}"
            .prop_filter("not a known command", |n| TrainerCommand::parse(&format!(
                "({n})"
            ))
            .map_or(true, |c| matches!(c, TrainerCommand::Unknown(_))))
            .prop_map(|n| C::Unknown(Sexp::predicate(&n, [Sexp::atom("1")]))),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2_000))]

    #[test]
    fn generated_commands_round_trip(commands in proptest::collection::vec(command(), 1..6)) {
        let mut text = String::new();
        write_commands(&mut text, &commands);
        let parsed: Vec<TrainerCommand> = parse_commands(&text)
            .unwrap()
            .into_iter()
            .collect::<Result<_, _>>()
            .unwrap();
        prop_assert_eq!(&parsed, &commands);
        let mut again = String::new();
        write_commands(&mut again, &parsed);
        prop_assert_eq!(again, text);
    }

    #[test]
    fn arbitrary_text_never_panics(text in "[()a-zA-Z0-9 .\\-]{0,80}") {
        if let Ok(results) = parse_commands(&text) {
            for command in results.into_iter().flatten() {
                let written = command.to_string();
                prop_assert_eq!(TrainerCommand::parse(&written).ok(), Some(command));
            }
        }
    }
}
