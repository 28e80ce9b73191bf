use super::*;
use crate::error::ErrorKind;

#[test]
fn one_result_per_predicate() {
    let results =
        parse_commands("(playMode PlayOn)(ball (pos nan 0 0))(foo 1 (bar))x(dropBall)").unwrap();
    assert_eq!(results.len(), 5);
    assert_eq!(results[0], Ok(TrainerCommand::PlayMode(PlayMode::PlayOn)));
    let err = results[1].as_ref().unwrap_err();
    assert_eq!(err.offset, 28);
    assert!(err.to_string().contains("ball pos x"), "{err}");
    assert_eq!(
        results[2],
        Ok(TrainerCommand::Unknown(
            Sexp::parse_message("(foo 1 (bar))").unwrap().remove(0)
        ))
    );
    assert!(results[3].is_err());
    assert_eq!(results[4], Ok(TrainerCommand::DropBall));
}

#[test]
fn sub_parameters_in_any_order() {
    let cmd = TrainerCommand::parse("(agent (pos 1 2 0.35)(unum 7) (team Right))").unwrap();
    assert_eq!(
        cmd,
        TrainerCommand::Agent(AgentCommand {
            target: Target::player(Team::Right, 7),
            pos: Some([1.0, 2.0, 0.35]),
            ..AgentCommand::default()
        })
    );
    assert_eq!(
        cmd.to_string(),
        "(agent (team Right) (unum 7) (pos 1 2 0.35))"
    );
}

#[test]
fn teams_and_codes() {
    for team in [Team::None, Team::Left, Team::Right] {
        assert_eq!(Team::from_name(team.name()), Some(team));
        assert_eq!(Team::from_code(team.code()), Some(team));
    }
    assert_eq!(Team::from_name("left"), None);
    let err = TrainerCommand::parse("(kickOff Middle)").unwrap_err();
    assert_eq!(err.offset, 9);
    assert!(matches!(err.kind, ErrorKind::Unknown { what: "team", .. }));
}

#[test]
fn set_joints_extension() {
    let cmd =
        TrainerCommand::parse("(setJoints (unum 3) (hj1 -20.5) (team Left) (rle3 45))").unwrap();
    assert_eq!(
        cmd,
        TrainerCommand::SetJoints(JointAngles {
            target: Target::player(Team::Left, 3),
            angles: vec![("hj1".into(), -20.5), ("rle3".into(), 45.0)],
            standing: true,
            torso: None,
        })
    );
    assert_eq!(
        cmd.to_string(),
        "(setJoints (team Left) (unum 3) (hj1 -20.5) (rle3 45))"
    );
    let cmd =
        TrainerCommand::parse("(setJoints (team Right) (unum 1) (standing 0) (llj4 10))").unwrap();
    assert_eq!(
        cmd.to_string(),
        "(setJoints (team Right) (unum 1) (llj4 10) (standing 0))"
    );
    assert_eq!(TrainerCommand::parse(&cmd.to_string()).unwrap(), cmd);
    let cmd =
        TrainerCommand::parse("(setJoints (team Left) (unum 1) (torso 2 0 0 0) (hj1 5))").unwrap();
    let TrainerCommand::SetJoints(j) = &cmd else {
        panic!("{cmd:?}")
    };
    assert_eq!(j.torso, Some([1.0, 0.0, 0.0, 0.0]));
    assert_eq!(
        cmd.to_string(),
        "(setJoints (team Left) (unum 1) (hj1 5) (torso 1 0 0 0))"
    );
    assert_eq!(TrainerCommand::parse(&cmd.to_string()).unwrap(), cmd);
    for bad in [
        "(setJoints (team Left) (unum 1) (torso 0 0 0 0))",
        "(setJoints (team Left) (unum 1) (torso 1 0 0))",
        "(setJoints (team Left) (unum 1) (torso 1 0 0 inf))",
        "(setJoints (team Left) (unum 1) (hj1 nan))",
        "(setJoints (team Left) (unum 1) (hj1 1) (hj1 2))",
        "(setJoints (team Left) (unum 1) (hj1))",
        "(setJoints (team Left) (unum 1) (standing 2))",
        "(setJoints (team Left) (team Left) (hj1 1))",
        "(setJoints hj1)",
    ] {
        assert!(TrainerCommand::parse(bad).is_err(), "{bad}");
    }
}

#[test]
fn ground_truth_extension() {
    let cmd = TrainerCommand::parse("(groundTruth)").unwrap();
    assert_eq!(
        cmd,
        TrainerCommand::GroundTruth {
            target: Target::SELECTED,
            enable: true
        }
    );
    assert_eq!(cmd.to_string(), "(groundTruth (enable 1))");
    let cmd = TrainerCommand::parse("(groundTruth (enable 0) (team Right) (unum 2))").unwrap();
    assert_eq!(
        cmd,
        TrainerCommand::GroundTruth {
            target: Target::player(Team::Right, 2),
            enable: false
        }
    );
    assert_eq!(TrainerCommand::parse(&cmd.to_string()).unwrap(), cmd);
    assert!(TrainerCommand::parse("(groundTruth (enable yes))").is_err());
    assert!(TrainerCommand::parse("(groundTruth (colour red))").is_err());
}

#[test]
fn ack_extension() {
    let cmd = TrainerCommand::parse("(ack 17)").unwrap();
    assert_eq!(cmd, TrainerCommand::Ack("17".into()));
    assert_eq!(cmd.to_string(), "(ack 17)");
    let long = "x".repeat(ACK_ID_MAX + 1);
    for bad in ["(ack)", "(ack 1 2)", "(ack (1))", "(ack \"q\")"] {
        assert!(TrainerCommand::parse(bad).is_err(), "{bad}");
    }
    let err = TrainerCommand::parse(&format!("(ack {long})")).unwrap_err();
    assert!(err.to_string().contains("ack id length"), "{err}");
}
