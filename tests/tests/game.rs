//! A scripted game through the real binary: kick-off, a goal from a ball the trainer puts in
//! the goal, the score and play mode in GS and on the monitor, the next kick-off to the team
//! that conceded, and the set pieces at their spots (kick-in at the crossing point, corner,
//! goal kick).

mod game_support;

use game_support::{Monitor, game_time, gs, join, mode, step, steps};
use spark_e2e::{Server, mypos};
use spark_protocol::PlayMode;
use spark_protocol::agent::Side;
use spark_protocol::monitor::FoulType;
use spark_protocol::trainer::Team;

const BALL_R: f64 = 0.042;

fn close(a: [f64; 3], b: [f64; 3], tol: f64) -> bool {
    a.iter().zip(&b).all(|(x, y)| (x - y).abs() <= tol)
}

/// Sends `before` and then `ball` to the trainer; returns the ball command (for the message).
fn monitor_cmd(monitor: &mut Monitor, before: &[&str], ball: &str) -> String {
    for c in before {
        monitor.command(c);
    }
    monitor.command(ball);
    ball.to_string()
}

/// After a ball command sent it out of play: within 10 cycles the mode is `want`, and once
/// the set piece's 1 s pause is over the monitor shows the ball at `spot`. Returns the last
/// perceptions.
fn out_of_play(
    what: &str,
    agents: &mut [spark_e2e::Client],
    monitor: &Monitor,
    want: PlayMode,
    spot: [f64; 3],
    tol: f64,
) -> Vec<spark_protocol::agent::Perception> {
    let p = steps(agents, 10);
    assert_eq!(mode(&p[0]), want, "after {what}");
    let p = steps(agents, 60);
    let (b, pm, ..) = monitor.at_time(game_time(&p[0]));
    assert_eq!(pm, Some(want.code().into()));
    let b = b.expect("the ball in the scene");
    assert!(close(b, spot, tol), "{want}: ball at {b:?}, spot {spot:?}");
    p
}

#[test]
fn scripted_game() {
    let server = Server::start(&["--train", "--ground-truth"]);
    let mut monitor = Monitor::watch(server.monitor());
    let mut agents = Vec::new();
    let home = join(&server, &mut agents, "rsg/agent/nao/nao.rsg", 1, "Home");
    let away = join(&server, &mut agents, "rsg/agent/nao/nao.rsg", 1, "Away");
    // The first GS after init announces team and number, once.
    let team = |p: &spark_protocol::agent::Perception| gs(p).team.zip(gs(p).unum);
    assert_eq!(team(&home), Some((Side::Left, 1)));
    assert_eq!(team(&away), Some((Side::Right, 1)));
    let p = steps(&mut agents, 5);
    assert!(p.iter().all(|p| gs(p).team.is_none()), "team sent once");
    assert_eq!(mode(&p[0]), PlayMode::BeforeKickOff);
    assert_eq!(game_time(&p[0]), 0.0);
    assert_eq!(
        (gs(&p[0]).score_left, gs(&p[0]).score_right),
        (Some(0), Some(0))
    );

    // Beam in BeforeKickOff, in each team's own frame: Home to (-3, 0), Away to its (-3, 0),
    // which is world (3, 0).
    let beams = ["(beam -3 0 0)".to_string(), "(beam -3 0 0)".to_string()];
    step(&mut agents, &beams);
    let p = steps(&mut agents, 2);
    let (h, a) = (mypos(&p[0]).unwrap(), mypos(&p[1]).unwrap());
    assert!(
        (h[0] + 3.0).abs() < 0.05 && h[1].abs() < 0.05,
        "home beamed: {h:?}"
    );
    assert!(
        (a[0] - 3.0).abs() < 0.05 && a[1].abs() < 0.05,
        "away beamed: {a:?}"
    );

    // Kick-off for the right team; the clock runs. The ball dropped on Home's head is the
    // first touch: play on.
    monitor.command("(kickOff Right)");
    let p = steps(&mut agents, 5);
    assert_eq!(mode(&p[0]), PlayMode::KickOffRight);
    assert!(game_time(&p[0]) > 0.0);
    let t0 = game_time(&p[0]);
    monitor.command(&format!("(ball (pos {} {} 0.9) (vel 0 0 0))", h[0], h[1]));
    let mut seen_play_on = false;
    for _ in 0..40 {
        let p = step(&mut agents, &[]);
        seen_play_on |= mode(&p[0]) == PlayMode::PlayOn;
    }
    assert!(seen_play_on, "a touch in KickOff_Right starts play");

    // Beam is refused in play.
    step(&mut agents, &["(beam -8 4 0)".to_string()]);
    let p = steps(&mut agents, 2);
    let h2 = mypos(&p[0]).unwrap();
    assert!((h2[0] + 8.0).abs() > 1.0, "no beam in PlayOn: {h2:?}");

    // The trainer puts the ball in the left goal: a goal for the right team.
    monitor.command("(ball (pos -15.3 0 0.3) (vel 0 0 0))");
    let p = steps(&mut agents, 2);
    for q in &p {
        assert_eq!(mode(q), PlayMode::GoalRight);
        assert_eq!((gs(q).score_left, gs(q).score_right), (Some(0), Some(1)));
        assert!(game_time(q) > t0);
    }
    let (_, pm, sl, sr) = monitor.at_time(game_time(&p[0]));
    assert_eq!(
        (pm, sl, sr),
        (Some(PlayMode::GoalRight.code().into()), Some(0), Some(1))
    );
    // Beam is allowed after a goal.
    step(&mut agents, &["(beam -4 1 0)".to_string()]);
    let p = steps(&mut agents, 2);
    let h3 = mypos(&p[0]).unwrap();
    assert!(
        (h3[0] + 4.0).abs() < 0.05 && (h3[1] - 1.0).abs() < 0.05,
        "beam after a goal: {h3:?}"
    );
    // After the 3 s pause the team that conceded kicks off, the ball at the centre.
    let p = steps(&mut agents, 150);
    assert_eq!(mode(&p[0]), PlayMode::KickOffLeft);
    assert_eq!(mode(&p[1]), PlayMode::KickOffLeft);
    let (b, ..) = monitor.at_time(game_time(&p[0]));
    assert!(
        close(b.unwrap(), [0.0, 0.0, BALL_R], 0.01),
        "ball at the centre: {b:?}"
    );

    // Home touches the ball again (dropped on its head): play on, Home touched last.
    monitor.command(&format!("(ball (pos {} {} 0.9) (vel 0 0 0))", h3[0], h3[1]));
    let p = steps(&mut agents, 40);
    assert_eq!(mode(&p[0]), PlayMode::PlayOn);

    // Over the side line at x = 5: a kick-in for the other team at the crossing point.
    let p = out_of_play(
        &monitor_cmd(&mut monitor, &[], "(ball (pos 5 9.9 0.042) (vel 0 2 0))"),
        &mut agents,
        &monitor,
        PlayMode::KickInRight,
        [5.0, 10.0 - BALL_R, BALL_R],
        0.05,
    );
    assert_eq!(gs(&p[0]).play_mode, Some(PlayMode::KickInRight));
    // Over the left goal line beside the goal, last touched by the left team (defending
    // there): a corner for the right team, at SimSpark's corner spot.
    let corner = [-(15.0 - BALL_R), (20.0 + 2.1) / 4.0 - BALL_R, BALL_R];
    let cmds = ["(playMode PlayOn)"];
    let ball = "(ball (pos -14.95 6 0.042) (vel -2 0 0))";
    let done = monitor_cmd(&mut monitor, &cmds, ball);
    out_of_play(
        &done,
        &mut agents,
        &monitor,
        PlayMode::CornerKickRight,
        corner,
        0.01,
    );
    // Over the right goal line, last touched by the attacking left team: a goal kick for the
    // right team, 1 m in front of its goal.
    let ball = "(ball (pos 14.95 -5 0.042) (vel 2 0 0))";
    let done = monitor_cmd(&mut monitor, &cmds, ball);
    let p = out_of_play(
        &done,
        &mut agents,
        &monitor,
        PlayMode::GoalKickRight,
        [14.0, 0.0, BALL_R],
        0.01,
    );
    // Both agents saw the same game throughout.
    assert_eq!(gs(&p[0]), gs(&p[1]));
}

#[test]
fn half_time_and_game_over() {
    let server = Server::start(&["--train"]);
    let mut monitor = Monitor::watch(server.monitor());
    let mut agents = Vec::new();
    join(&server, &mut agents, "rsg/agent/nao/nao.rsg", 2, "Clock");
    monitor.command("(kickOff Left)");
    monitor.command("(time 299.9)");
    let p = steps(&mut agents, 10);
    assert_eq!(mode(&p[0]), PlayMode::BeforeKickOff, "half time");
    assert_eq!(game_time(&p[0]), 300.0, "the clock stops at half time");
    monitor.command("(kickOff None)");
    let p = steps(&mut agents, 2);
    assert_eq!(
        mode(&p[0]),
        PlayMode::KickOffRight,
        "the right team starts the second half"
    );
    monitor.command("(score (left 2) (right 3))");
    monitor.command("(time 599.95)");
    let p = steps(&mut agents, 10);
    assert_eq!(mode(&p[0]), PlayMode::GameOver);
    assert_eq!(game_time(&p[0]), 600.0);
    assert_eq!(
        (gs(&p[0]).score_left, gs(&p[0]).score_right),
        (Some(2), Some(3))
    );
    let (_, _, sl, sr) = monitor.at_time(600.0);
    assert_eq!((sl, sr), (Some(2), Some(3)));
}

#[test]
fn rule_flags_reach_the_referee() {
    // A 1 s single half with an automatic kick-off after 0.2 s: no trainer needed.
    let server = Server::start(&[
        "--train",
        "--half-time",
        "1",
        "--single-half",
        "--automatic-kick-off",
        "--wait-before-kick-off",
        "0.2",
    ]);
    let mut agents = Vec::new();
    join(&server, &mut agents, "rsg/agent/nao/nao.rsg", 1, "Short");
    let mut modes = Vec::new();
    for _ in 0..150 {
        let p = steps(&mut agents, 1);
        modes.push((mode(&p[0]), game_time(&p[0])));
    }
    let kick_off = modes
        .iter()
        .position(|(m, _)| *m != PlayMode::BeforeKickOff);
    assert!(kick_off.is_some_and(|k| (9..=12).contains(&k)), "{modes:?}");
    let (last_mode, last_time) = *modes.last().unwrap();
    assert_eq!(last_mode, PlayMode::GameOver, "{modes:?}");
    assert_eq!(
        last_time, 1.0,
        "the clock stops at the end of the only half"
    );
}

#[test]
fn illegal_defence_is_reported_to_monitors() {
    let server = Server::start(&["--train", "--ground-truth"]);
    let mut monitor = Monitor::watch(server.monitor());
    let mut agents = Vec::new();
    for unum in 1..=4 {
        join(&server, &mut agents, "rsg/agent/nao/nao.rsg", unum, "Wall");
    }
    // All four in their own penalty area (x in [-15, -13.2], |y| <= 3).
    let beams: Vec<String> = (0..4)
        .map(|i| format!("(beam -14 {} 0)", -1.8 + 1.2 * i as f64))
        .collect();
    step(&mut agents, &beams);
    steps(&mut agents, 2);
    // Fouls count only once the game runs.
    monitor.command("(kickOff Left)");
    let p = steps(&mut agents, 4);
    let fouls = monitor.fouls_at(game_time(&p[0]));
    assert_eq!(fouls.len(), 1, "{fouls:?}");
    let f = fouls[0];
    assert_eq!(f.kind, FoulType::IllegalDefence);
    assert_eq!(f.team, Team::Left);
    assert_ne!(f.unum, 1, "the goalie is never the one moved");
    let moved = mypos(&p[(f.unum - 1) as usize]).unwrap();
    assert!(moved[0] > -13.2, "moved out of the area: {moved:?}");
    let inside = p
        .iter()
        .filter(|q| mypos(q).is_some_and(|m| m[0] < -13.2 && m[1].abs() < 3.0))
        .count();
    assert_eq!(inside, 3);
}

#[test]
fn trainer_selection_moves_and_repositions_players() {
    let server = Server::start(&["--train", "--ground-truth"]);
    let mut monitor = Monitor::watch(server.monitor());
    let mut agents = Vec::new();
    join(&server, &mut agents, "rsg/agent/nao/nao.rsg", 1, "Home");
    join(&server, &mut agents, "rsg/agent/nao/nao.rsg", 2, "Home");
    step(
        &mut agents,
        &["(beam -2 -3 0)".into(), "(beam -5 2 0)".into()],
    );
    steps(&mut agents, 2);
    // (agent) without team and number moves the selected player 2.5 m towards its goal.
    monitor.command("(select (team Left) (unum 2))");
    monitor.command("(agent)");
    let p = steps(&mut agents, 2);
    let at = mypos(&p[1]).unwrap();
    assert!(
        (at[0] + 7.5).abs() < 0.1 && (at[1] - 2.0).abs() < 0.1,
        "moved back: {at:?}"
    );
    // (select) goes on to the next player (wrapping to number 1); (repos) sends it to its
    // off-field spot, x = -0.6 (7 - 1), on the side away from the ball.
    monitor.command("(select)");
    monitor.command("(repos)");
    let p = steps(&mut agents, 2);
    let at = mypos(&p[0]).unwrap();
    assert!(
        (at[0] + 3.6).abs() < 0.5 && (at[1].abs() - 10.5).abs() < 0.5,
        "repositioned: {at:?}"
    );
}

#[test]
fn pass_mode_and_its_scoring_wait() {
    let server = Server::start(&["--train", "--ground-truth"]);
    let mut monitor = Monitor::watch(server.monitor());
    let mut agents = Vec::new();
    join(&server, &mut agents, "rsg/agent/nao/nao.rsg", 3, "Home");
    step(&mut agents, &["(beam -3 0 0)".into()]);
    steps(&mut agents, 2);
    monitor.command("(playMode PlayOn)");
    let me = mypos(&steps(&mut agents, 1)[0]).unwrap();
    // A resting ball 0.3 m ahead, nobody else near: the pass request is granted.
    monitor.command(&format!(
        "(ball (pos {} {} 0.042) (vel 0 0 0))",
        me[0] + 0.3,
        me[1]
    ));
    steps(&mut agents, 5);
    step(&mut agents, &["(pass)".into()]);
    let p = steps(&mut agents, 1);
    assert_eq!(mode(&p[0]), PlayMode::PassLeft);
    // It ends after 4 s; then the team may not score for 10 s, which monitors are told.
    let p = steps(&mut agents, 200);
    assert_eq!(mode(&p[0]), PlayMode::PlayOn);
    let wait = monitor.pass_wait_left_at(game_time(&p[0]));
    assert!(
        wait.is_some_and(|w| w > 5.0 && w <= 10.0),
        "scoring wait {wait:?}"
    );
    // A goal now is a goal kick for the defenders instead.
    monitor.command("(ball (pos 15.3 0 0.3) (vel 0 0 0))");
    let p = steps(&mut agents, 2);
    assert_eq!(mode(&p[0]), PlayMode::GoalKickRight);
    assert_eq!(
        (gs(&p[0]).score_left, gs(&p[0]).score_right),
        (Some(0), Some(0))
    );
}
