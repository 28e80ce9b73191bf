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
