//! Every agent message recorded from the real SimSpark parses, and perceptions format back
//! byte for byte.

mod common;

use spark_protocol::PlayMode;
use spark_protocol::agent::{Command, Percept, Perception, Seen, Side, Speaker};

#[test]
fn every_recorded_perception_round_trips_byte_for_byte() {
    let mut count = 0;
    for r in common::all_recorded().iter().filter(|r| r.kind == 'P') {
        let p = Perception::parse(r.payload.as_bytes())
            .unwrap_or_else(|e| panic!("{}:{}: {e}", r.file, r.line));
        assert!(
            !p.percepts.iter().any(|x| matches!(x, Percept::Other(_))),
            "{}:{}: untyped percept",
            r.file,
            r.line
        );
        // The fast path for SimSpark's layout and the general decoder read the same thing.
        let doc = spark_protocol::Document::parse(&r.payload).unwrap();
        let general = Perception::from_document(&doc).unwrap();
        assert_eq!(
            format!("{p:?}"),
            format!("{general:?}"),
            "{}:{}",
            r.file,
            r.line
        );
        let mut out = String::new();
        p.write(&mut out);
        assert_eq!(out, r.payload, "{}:{}", r.file, r.line);
        count += 1;
    }
    assert!(count > 800, "only {count} perceptions");
}

#[test]
fn every_recorded_command_parses_and_survives_a_round_trip() {
    let mut count = 0;
    for r in common::all_recorded().iter().filter(|r| r.kind == 'C') {
        let commands: Vec<Command> = Command::parse_message(r.payload.as_bytes())
            .unwrap()
            .into_iter()
            .collect::<Result<_, _>>()
            .unwrap_or_else(|e| panic!("{}:{}: {e}", r.file, r.line));
        assert!(!commands.iter().any(|c| matches!(c, Command::Unknown(_))));
        let mut out = String::new();
        Command::write_message(&commands, &mut out);
        let again: Vec<Command> = Command::parse_message(out.as_bytes())
            .unwrap()
            .into_iter()
            .collect::<Result<_, _>>()
            .unwrap();
        assert_eq!(again, commands, "{}:{}", r.file, r.line);
        // Commands written in shortest form by the recording client come back identical, up
        // to a space between an init's parts (clients write both `(unum 1)(teamname A)` and
        // `(unum 1) (teamname A)`).
        if numbers_in_shortest_form(&r.payload) {
            assert_eq!(out, r.payload.replace(") (", ")("), "{}:{}", r.file, r.line);
        }
        count += 1;
    }
    assert!(count > 800, "only {count} commands");
}

#[test]
fn recorded_perceptions_carry_the_expected_values() {
    let recorded = common::all_recorded();
    let first = recorded
        .iter()
        .find(|r| r.file == "agent_first20.txt" && r.kind == 'P')
        .unwrap();
    let p = Perception::parse(first.payload.as_bytes()).unwrap();
    assert_eq!(p.time(), Some(48.94));
    let gs = p.game_state().unwrap();
    assert_eq!(gs.play_mode, Some(PlayMode::BeforeKickOff));
    assert_eq!(
        (gs.score_left, gs.score_right, gs.time),
        (Some(0), Some(0), Some(0.0))
    );
    assert_eq!(p.hinge_joints().count(), 22);
    let vision = p.vision().unwrap();
    assert_eq!(vision.object("F1L").unwrap().distance, 18.67);
    assert_eq!(vision.lines().count(), 9);

    // The third perception carries the one-time (unum)(team) after init.
    let third = recorded
        .iter()
        .filter(|r| r.file == "agent_first20.txt" && r.kind == 'P')
        .nth(2)
        .unwrap();
    let gs = Perception::parse(third.payload.as_bytes()).unwrap();
    let gs = gs.game_state().unwrap();
    assert_eq!((gs.unum, gs.team), (Some(1), Some(Side::Left)));

    // Hear, self echo, other players' parts and the type-4 robot's toes.
    let mut heard_self = 0;
    let mut heard_other = 0;
    let mut players = 0;
    let mut toes = 0;
    for r in recorded
        .iter()
        .filter(|r| r.file == "two_agents_say_hear.txt" && r.kind == 'P')
    {
        let p = Perception::parse(r.payload.as_bytes()).unwrap();
        for h in p.hear() {
            match h.speaker {
                Speaker::Myself => heard_self += 1,
                Speaker::Direction(d) => {
                    heard_other += 1;
                    assert!((-180.0..=180.0).contains(&d));
                }
            }
            assert!(
                h.message.len() <= 20,
                "a message over 20 characters was delivered"
            );
        }
        if let Some(v) = p.vision() {
            players += v.players().count();
            for item in &v.items {
                if let Seen::Player(pl) = item {
                    assert!(pl.team.starts_with("Ref"));
                    assert!(pl.id == 1 || pl.id == 2);
                }
            }
        }
        if p.hinge_joints().count() == 24 {
            assert!(p.joint_angle("rlj7").is_some() && p.joint_angle("llj7").is_some());
            toes += 1;
        }
    }
    assert!(
        heard_self >= 3 && heard_other >= 3,
        "{heard_self} {heard_other}"
    );
    assert!(players > 10 && toes > 10, "{players} {toes}");
}

/// Whether every number in `payload` is written as Rust's shortest round-trip form.
fn numbers_in_shortest_form(payload: &str) -> bool {
    payload
        .split(['(', ')', ' '])
        .filter_map(|tok| tok.parse::<f64>().ok().map(|v| (tok, v)))
        .all(|(tok, v)| v.to_string() == tok)
}
