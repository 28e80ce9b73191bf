//! The referee on a real world with real robots.

use spark_protocol::PlayMode;
use spark_protocol::agent::Side;

use super::*;
use crate::world::WorldConfig;

fn nao() -> spark_rsg::PhysicsView {
    spark_rsg::load_robot(&spark_rsg::SearchPath::new(), spark_rsg::NAO, &[]).unwrap()
}

/// A world with one robot per side standing in its own half.
fn two_players() -> (World, Vec<Player>) {
    let mut world = World::new(WorldConfig::default());
    let model = nao();
    let a = world.spawn_robot(&model, -5.0, 0.0, -90.0).unwrap();
    let b = world.spawn_robot(&model, 5.0, 0.0, 90.0).unwrap();
    let players = vec![
        Player {
            robot: a,
            side: Side::Left,
            unum: 2,
        },
        Player {
            robot: b,
            side: Side::Right,
            unum: 2,
        },
    ];
    (world, players)
}

fn run(game: &mut Game, world: &mut World, players: &[Player], cycles: usize) {
    for _ in 0..cycles {
        world.step();
        game.update(world, players, 0.02);
    }
}

#[test]
fn time_stands_before_kick_off_and_runs_after() {
    let (mut world, players) = two_players();
    let mut game = Game::default();
    run(&mut game, &mut world, &players, 10);
    assert_eq!(game.play_mode(), PlayMode::BeforeKickOff);
    assert_eq!(game.time(), 0.0);
    game.kick_off(&mut world, None);
    assert_eq!(game.play_mode(), PlayMode::KickOffLeft);
    run(&mut game, &mut world, &players, 50);
    assert!((game.time() - 1.0).abs() < 1e-9, "{}", game.time());
    assert!(!game.beam_allowed());
}

#[test]
fn ball_in_the_right_goal_scores_for_left_and_right_kicks_off() {
    let (mut world, players) = two_players();
    let mut game = Game::default();
    game.trainer_play_mode(&mut world, PlayMode::PlayOn);
    world.place_ball([15.3, 0.0, 0.1]);
    run(&mut game, &mut world, &players, 1);
    assert_eq!(game.play_mode(), PlayMode::GoalLeft);
    assert_eq!(game.scores(), (1, 0));
    assert!(game.beam_allowed());
    run(&mut game, &mut world, &players, 151);
    assert_eq!(game.play_mode(), PlayMode::KickOffRight);
    let b = world.ball_position();
    assert!(b.x.abs() < 1e-3 && b.y.abs() < 1e-3, "{b:?}");
}

#[test]
fn set_piece_spots() {
    let r = Rules::default();
    let last = Vector3::new(3.0, 9.9, 0.042);
    let k = place::spot(&r, PlayMode::KickInRight, last, last);
    assert!((k - Vector3::new(3.0, 10.0 - 0.042, 0.042)).norm() < 1e-9);
    let c = place::spot(
        &r,
        PlayMode::CornerKickLeft,
        Vector3::new(15.5, -4.0, 0.0),
        last,
    );
    assert!(
        (c - Vector3::new(15.0 - 0.042, -5.483, 0.042)).norm() < 1e-9,
        "{c:?}"
    );
    let g = place::spot(&r, PlayMode::GoalKickRight, Vector3::zeros(), last);
    assert!((g - Vector3::new(14.0, 0.0, 0.042)).norm() < 1e-9);
    let f = place::spot(
        &r,
        PlayMode::FreeKickLeft,
        Vector3::new(-14.0, 1.0, 0.0),
        last,
    );
    assert!((f - Vector3::new(-13.2, 3.0, 0.042)).norm() < 1e-9, "{f:?}");
}

#[test]
fn ball_over_the_side_line_after_a_touch_is_a_kick_in_for_the_others() {
    let (mut world, players) = two_players();
    let mut game = Game::default();
    game.trainer_play_mode(&mut world, PlayMode::PlayOn);
    game.last_touch = Some(Touch {
        side: Side::Left,
        unum: 2,
        time: 0.0,
    });
    world.set_ball(Some([4.0, 9.9, 0.042]), Some([0.0, 2.0, 0.0]));
    run(&mut game, &mut world, &players, 10);
    assert_eq!(game.play_mode(), PlayMode::KickInRight);
    run(&mut game, &mut world, &players, 60);
    let b = world.ball_position();
    assert!((b.y - (10.0 - 0.042)).abs() < 1e-3, "{b:?}");
    assert!((b.x - 4.0).abs() < 0.1, "{b:?}");
}

#[test]
fn a_fourth_defender_in_the_own_area_is_moved_out_with_a_foul_record() {
    let mut world = World::new(WorldConfig::default());
    let model = nao();
    let players: Vec<Player> = (0..4)
        .map(|i| Player {
            robot: world
                .spawn_robot(&model, -14.0, -1.5 + i as f64, -90.0)
                .unwrap(),
            side: Side::Left,
            unum: i + 1,
        })
        .collect();
    let mut game = Game::default();
    game.trainer_play_mode(&mut world, PlayMode::PlayOn);
    run(&mut game, &mut world, &players, 2);
    let rules = Rules::default();
    let inside = players
        .iter()
        .filter(|p| {
            let t = world.torso_pose(p.robot).translation.vector;
            rules.in_penalty_area(-1.0, t.x, t.y)
        })
        .count();
    assert_eq!(inside, 3);
    let fouls = game.recent_fouls();
    assert_eq!(fouls.len(), 1, "{fouls:?}");
    assert_eq!(
        fouls[0].kind,
        spark_protocol::monitor::FoulType::IllegalDefence
    );
    assert_ne!(fouls[0].unum, 1, "the goalie is never the one moved");
    let view = game.view(None, None);
    assert_eq!(view.fouls.len(), 1);
}

#[test]
fn beam_only_before_kick_off_and_after_goals() {
    let (mut world, _) = two_players();
    let mut game = Game::default();
    assert!(game.beam_allowed());
    game.kick_off(&mut world, Some(Side::Right));
    assert!(!game.beam_allowed());
    game.score_goal(Side::Left);
    assert!(game.beam_allowed());
    assert_eq!(game.scores(), (1, 0));
}

fn angle(world: &World, id: crate::world::RobotId, name: &str) -> f64 {
    world
        .sense(id)
        .percepts
        .iter()
        .find_map(|p| match p {
            spark_protocol::agent::Percept::HingeJoint(j) if j.name == name => Some(j.angle),
            _ => None,
        })
        .expect("joint")
}

#[test]
fn an_arm_in_the_torso_freezes_the_arm_joints_for_a_second() {
    let mut world = World::new(WorldConfig::default());
    let model = nao();
    let id = world.spawn_robot(&model, -5.0, 0.0, -90.0).unwrap();
    let players = [Player {
        robot: id,
        side: Side::Left,
        unum: 2,
    }];
    assert!(world.self_collisions(id, 0.04).is_empty(), "standing");
    let mut game = Game::default();
    game.trainer_play_mode(&mut world, PlayMode::PlayOn);
    run(&mut game, &mut world, &players, 5);
    assert!(game.recent_fouls().is_empty());
    // The right lower arm turned into the torso, no box axis parallel to another (SimSpark's
    // test never finds boxes with parallel axes colliding, so knock knees from the hip rolls
    // alone do not count), every joint inside its stops (at a stop the range guard would
    // ignore the command after the thaw, as SimSpark does).
    let pose = [
        ("raj1", -70f64.to_radians()),
        ("raj3", -45f64.to_radians()),
        ("raj4", 60f64.to_radians()),
    ];
    world.set_joint_angles(id, &pose, false).unwrap();
    assert!(!world.self_collisions(id, 0.04).is_empty());
    game.update(&mut world, &players, 0.02);
    let fouls = game.recent_fouls();
    assert_eq!(fouls.len(), 1, "{fouls:?}");
    assert_eq!(
        fouls[0].kind,
        spark_protocol::monitor::FoulType::SelfCollision
    );
    // How far raj1 turns in `n` cycles commanded at 2 rad/s.
    let push = |world: &mut World, game: &mut Game, n: usize| {
        let start = angle(world, id, "raj1");
        for _ in 0..n {
            world.set_hinge_velocity(id, "rae1", 2.0).unwrap();
            world.step();
            game.update(world, &players, 0.02);
        }
        angle(world, id, "raj1") - start
    };
    // Frozen: commands to the arm are ignored.
    let held = push(&mut world, &mut game, 20);
    assert!(held.abs() < 2.0, "frozen, moved {held} deg");
    // Thawed after 1 s: the joint follows its command again.
    run(&mut game, &mut world, &players, 40);
    let moved = push(&mut world, &mut game, 10);
    assert!(moved > 5.0, "thawed, moved {moved} deg");
}

/// Left 5 runs at 1 m/s along +x into Right 6 for 100 cycles with the ball at `ball`; the foul
/// records and Left 5's final torso position.
fn run_into_opponent(ball: [f64; 3]) -> (Vec<fouls::FoulRecord>, Vector3<f64>) {
    let mut world = World::new(WorldConfig::default());
    let model = nao();
    let a = world.spawn_robot(&model, -5.7, 0.0, -90.0).unwrap();
    let b = world.spawn_robot(&model, -5.0, 0.0, 90.0).unwrap();
    let players = [
        Player {
            robot: a,
            side: Side::Left,
            unum: 5,
        },
        Player {
            robot: b,
            side: Side::Right,
            unum: 6,
        },
    ];
    let mut game = Game::default();
    game.trainer_play_mode(&mut world, PlayMode::PlayOn);
    world.place_ball(ball);
    let mut records = Vec::new();
    for _ in 0..100 {
        let t = world.torso_pose(a).translation.vector;
        if records.is_empty() {
            world.translate_torso(a, [t.x + 0.02, t.y, t.z]);
        }
        world.step();
        game.update(&mut world, &players, 0.02);
        for f in game.recent_fouls() {
            if !records
                .iter()
                .any(|r: &fouls::FoulRecord| r.index == f.index)
            {
                records.push(*f);
            }
        }
    }
    (records, world.torso_pose(a).translation.vector)
}

#[test]
fn running_into_an_opponent_away_from_the_ball_is_charging() {
    let (fouls, at) = run_into_opponent([0.0, 5.0, 0.042]);
    let f = fouls.first().copied().expect("a foul");
    assert_eq!(f.kind, spark_protocol::monitor::FoulType::Charging, "{f:?}");
    assert_eq!((f.side, f.unum), (Side::Left, 5));
    // Held, then moved off the field (y = ±10.5).
    assert!((at.y.abs() - 10.5).abs() < 1.0, "moved off: {at:?}");
}

#[test]
fn running_at_the_ball_between_two_opponents_is_no_charging() {
    let (fouls, _) = run_into_opponent([-5.35, 0.0, 0.042]);
    assert!(
        fouls
            .iter()
            .all(|f| f.kind != spark_protocol::monitor::FoulType::Charging),
        "{fouls:?}"
    );
}
