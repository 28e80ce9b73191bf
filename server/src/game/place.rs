//! Where the referee puts the ball and the players (§5.5): set-piece spots, clearing players
//! from the ball or from a half, and SimSpark's "safe reposition".

use nalgebra::{Vector2, Vector3};
use spark_protocol::PlayMode;
use spark_protocol::agent::Side;

use super::{Player, Rules, other, own_sign};
use crate::world::World;

/// Corner-kick spot's |y| (SimSpark's "temporary value for RoboCup 2012", §10 item 22):
/// (FieldWidth + GoalWidth) / 4 − ball radius.
pub fn corner_y(rules: &Rules) -> f64 {
    (rules.field_width + rules.goal_width) / 4.0 - rules.ball_radius
}

/// Whether `mode` is a set piece (kick-in, corner, goal kick, free kick, direct free kick).
pub fn is_set_piece(mode: PlayMode) -> bool {
    kicking_side(mode).is_some()
        && !matches!(
            mode,
            PlayMode::KickOffLeft
                | PlayMode::KickOffRight
                | PlayMode::GoalLeft
                | PlayMode::GoalRight
                | PlayMode::PassLeft
                | PlayMode::PassRight
                | PlayMode::OffsideLeft
                | PlayMode::OffsideRight
        )
}

/// The team a mode favours (kick-offs, set pieces, goals, pass modes).
pub fn kicking_side(mode: PlayMode) -> Option<Side> {
    use PlayMode::*;
    match mode {
        KickOffLeft | KickInLeft | CornerKickLeft | GoalKickLeft | OffsideLeft | GoalLeft
        | FreeKickLeft | DirectFreeKickLeft | PassLeft => Some(Side::Left),
        KickOffRight | KickInRight | CornerKickRight | GoalKickRight | OffsideRight | GoalRight
        | FreeKickRight | DirectFreeKickRight | PassRight => Some(Side::Right),
        BeforeKickOff | PlayOn | GameOver => None,
    }
}

/// Whether a goal straight from a kick of this mode counts (corners, goal kicks and direct
/// free kicks; kick-ins, free kicks and kick-offs are indirect).
pub fn is_direct(mode: PlayMode) -> bool {
    use PlayMode::*;
    matches!(
        mode,
        CornerKickLeft
            | CornerKickRight
            | GoalKickLeft
            | GoalKickRight
            | DirectFreeKickLeft
            | DirectFreeKickRight
    )
}

/// The mode of `kind` (given as the left team's mode: kick-off, set piece, goal, pass) for
/// `side`.
pub fn mode_for(kind: PlayMode, side: Side) -> PlayMode {
    use PlayMode::*;
    match (kind, side) {
        (KickInLeft, Side::Left) => KickInLeft,
        (KickInLeft, Side::Right) => KickInRight,
        (CornerKickLeft, Side::Left) => CornerKickLeft,
        (CornerKickLeft, Side::Right) => CornerKickRight,
        (GoalKickLeft, Side::Left) => GoalKickLeft,
        (GoalKickLeft, Side::Right) => GoalKickRight,
        (FreeKickLeft, Side::Left) => FreeKickLeft,
        (FreeKickLeft, Side::Right) => FreeKickRight,
        (KickOffLeft, Side::Left) => KickOffLeft,
        (KickOffLeft, Side::Right) => KickOffRight,
        (GoalLeft, Side::Left) => GoalLeft,
        (GoalLeft, Side::Right) => GoalRight,
        (PassLeft, Side::Left) => PassLeft,
        (PassLeft, Side::Right) => PassRight,
        (m, _) => m,
    }
}

/// A ball spot inside a penalty area moves to the area's front corner on its y side.
pub fn out_of_penalty_area(rules: &Rules, at: Vector3<f64>) -> Vector3<f64> {
    for sign in [-1.0, 1.0] {
        if rules.in_penalty_area(sign, at.x, at.y) {
            let y = if at.y < 0.0 { -1.0 } else { 1.0 } * rules.penalty_half_width();
            return Vector3::new(sign * rules.penalty_front(), y, rules.ball_radius);
        }
    }
    at
}

/// The ball spot of set piece `mode` (§5.5), given the ball now and its last on-field spot.
pub fn spot(rules: &Rules, mode: PlayMode, ball: Vector3<f64>, last: Vector3<f64>) -> Vector3<f64> {
    use PlayMode::*;
    let r = rules.ball_radius;
    let side_y = |y: f64| if y < 0.0 { -1.0 } else { 1.0 };
    match mode {
        KickInLeft | KickInRight => Vector3::new(
            last.x.clamp(-rules.half_length(), rules.half_length()),
            side_y(last.y) * (rules.half_width() - r),
            r,
        ),
        CornerKickLeft | CornerKickRight => {
            let attack = -own_sign(kicking_side(mode).unwrap_or(Side::Left));
            Vector3::new(
                attack * (rules.half_length() - r),
                side_y(ball.y) * corner_y(rules),
                r,
            )
        }
        GoalKickLeft | GoalKickRight => {
            let own = own_sign(kicking_side(mode).unwrap_or(Side::Left));
            Vector3::new(own * (rules.half_length() - rules.goal_kick_dist), 0.0, r)
        }
        _ => {
            let at = Vector3::new(
                ball.x.clamp(-rules.half_length(), rules.half_length()),
                ball.y
                    .clamp(-(rules.half_width() - r), rules.half_width() - r),
                r,
            );
            out_of_penalty_area(rules, at)
        }
    }
}

/// Distance from a point to an axis-aligned footprint `[min_x, min_y, max_x, max_y]`.
fn distance_to(fp: &[f64; 4], p: Vector2<f64>) -> f64 {
    let dx = (fp[0] - p.x).max(0.0).max(p.x - fp[2]);
    let dy = (fp[1] - p.y).max(0.0).max(p.y - fp[3]);
    (dx * dx + dy * dy).sqrt()
}

/// Whether the footprint touches the disc of radius `r` around `c`.
pub fn touches_disc(fp: &[f64; 4], c: Vector2<f64>, r: f64) -> bool {
    distance_to(fp, c) < r
}

/// Whether the footprint lies entirely inside the disc.
pub fn inside_disc(fp: &[f64; 4], c: Vector2<f64>, r: f64) -> bool {
    [
        (fp[0], fp[1]),
        (fp[0], fp[3]),
        (fp[2], fp[1]),
        (fp[2], fp[3]),
    ]
    .iter()
    .all(|&(x, y)| (Vector2::new(x, y) - c).norm() <= r)
}

/// Whether the footprint reaches into the opponents' half.
pub fn in_opponent_half(fp: &[f64; 4], side: Side) -> bool {
    match side {
        Side::Left => fp[2] > 0.0,
        Side::Right => fp[0] < 0.0,
    }
}

/// Moves a player's torso to (x, y) on the ground plane it stands on (orientation kept,
/// velocities zeroed), searching a free spot nearby first (see [`safe_spot`]).
pub fn move_player(
    world: &mut World,
    players: &[Player],
    p: &Player,
    x: f64,
    y: f64,
    rules: &Rules,
) {
    let (x, y) = safe_spot(world, players, p, x, y, rules);
    let z = world.torso_pose(p.robot).translation.vector.z;
    world.translate_torso(p.robot, [x, y, z]);
}

/// SimSpark's safe reposition (§5.5), simplified: from the target outwards in 0.4 m rings
/// (up to 100 tries), the first spot at least two agent radii from every other robot, at
/// least 1 m from the ball and not inside a goal; the target itself if none is found.
pub fn safe_spot(
    world: &World,
    players: &[Player],
    me: &Player,
    x: f64,
    y: f64,
    rules: &Rules,
) -> (f64, f64) {
    let ball = world.ball_position();
    let others: Vec<Vector2<f64>> = players
        .iter()
        .filter(|q| q.robot != me.robot)
        .map(|q| {
            let t = world.torso_pose(q.robot).translation.vector;
            Vector2::new(t.x, t.y)
        })
        .collect();
    let min_ball = (2.0 * rules.agent_radius).max(rules.pass_mode_min_opp_ball_dist);
    let free = |x: f64, y: f64| {
        let p = Vector2::new(x, y);
        let in_goal = x.abs() > rules.half_length() && y.abs() < rules.goal_width / 2.0 + 0.1;
        !in_goal
            && (p - Vector2::new(ball.x, ball.y)).norm() >= min_ball
            && others
                .iter()
                .all(|o| (p - o).norm() >= 2.0 * rules.agent_radius)
    };
    let step = rules.agent_radius;
    let mut tries = 0;
    for ring in 0..6i32 {
        for i in -ring..=ring {
            for j in -ring..=ring {
                if i.abs().max(j.abs()) != ring {
                    continue;
                }
                tries += 1;
                if tries > 100 {
                    return (x, y);
                }
                let (cx, cy) = (x + step * i as f64, y + step * j as f64);
                if free(cx, cy) {
                    return (cx, cy);
                }
            }
        }
    }
    tracing::debug!(x, y, "no safe reposition spot found, using the target");
    (x, y)
}

/// Before a kick-off of `kicker` (and in BeforeKickOff with `kicker` None): players in the
/// wrong half go to x = ∓2.5; with a kicker, its opponents also leave the centre circle and
/// its own players in the opponents' half may stay only entirely inside the circle.
pub fn clear_for_kick_off(
    world: &mut World,
    players: &[Player],
    kicker: Option<Side>,
    rules: &Rules,
) {
    let centre = Vector2::zeros();
    let radius = rules.free_kick_distance;
    for p in players {
        let Some(fp) = world.robot_footprint(p.robot) else {
            continue;
        };
        let wrong_half = in_opponent_half(&fp, p.side);
        let must_move = match kicker {
            None => wrong_half,
            Some(k) if k == p.side => wrong_half && !inside_disc(&fp, centre, radius),
            Some(_) => wrong_half || touches_disc(&fp, centre, radius),
        };
        if must_move {
            let y = world.torso_pose(p.robot).translation.vector.y;
            move_player(
                world,
                players,
                p,
                own_sign(p.side) * rules.free_kick_move_dist,
                y,
                rules,
            );
        }
    }
}

/// At a set piece: opponents of `kicker` whose footprint touches the free-kick circle around
/// the ball go 2.5 m behind the ball towards their own goal (or 2.5 m towards the long axis
/// if that would be behind their goal line), keeping the other coordinate.
pub fn clear_opponents(world: &mut World, players: &[Player], kicker: Side, rules: &Rules) {
    let b = world.ball_position();
    let ball = Vector2::new(b.x, b.y);
    let d = rules.free_kick_move_dist;
    for p in players.iter().filter(|p| p.side == other(kicker)) {
        let Some(fp) = world.robot_footprint(p.robot) else {
            continue;
        };
        if !touches_disc(&fp, ball, rules.free_kick_distance) {
            continue;
        }
        let t = world.torso_pose(p.robot).translation.vector;
        let x = ball.x + own_sign(p.side) * d;
        if x.abs() <= rules.half_length() {
            move_player(world, players, p, x, t.y, rules);
        } else {
            let y = if ball.y > 0.0 { ball.y - d } else { ball.y + d };
            move_player(world, players, p, t.x, y, rules);
        }
    }
}

/// At a goal kick of `kicker`: opponents in its penalty area go to the area's front edge
/// minus 2.5 m (x = ∓10.7), keeping y.
pub fn clear_penalty_area(world: &mut World, players: &[Player], kicker: Side, rules: &Rules) {
    let sign = own_sign(kicker);
    let front = rules.penalty_front();
    for p in players.iter().filter(|p| p.side == other(kicker)) {
        let Some(fp) = world.robot_footprint(p.robot) else {
            continue;
        };
        let (lo, hi) = (fp[0] * sign, fp[2] * sign);
        let x_in = hi.max(lo) >= front;
        let y_in = fp[1] <= rules.penalty_half_width() && fp[3] >= -rules.penalty_half_width();
        if x_in && y_in {
            let y = world.torso_pose(p.robot).translation.vector.y;
            move_player(
                world,
                players,
                p,
                sign * (front - rules.free_kick_move_dist),
                y,
                rules,
            );
        }
    }
}

/// When a set-piece ball is first placed: kicking-team players closer than the repel
/// distance are pushed out to it, straight away from the ball.
pub fn repel_kickers(world: &mut World, kicker: Side, players: &[Player], rules: &Rules) {
    let b = world.ball_position();
    let ball = Vector2::new(b.x, b.y);
    for p in players.iter().filter(|p| p.side == kicker) {
        let t = world.torso_pose(p.robot).translation.vector;
        let d = Vector2::new(t.x, t.y) - ball;
        if d.norm() < rules.kick_repel_dist {
            let dir = if d.norm() > 1e-6 {
                d / d.norm()
            } else {
                Vector2::new(own_sign(kicker), 0.0)
            };
            let to = ball + dir * rules.kick_repel_dist;
            world.translate_torso(p.robot, [to.x, to.y, t.z]);
        }
    }
}

/// At a drop ball: every player whose footprint touches the free-kick circle goes 2.5 m
/// back towards its own goal.
pub fn clear_all(world: &mut World, players: &[Player], rules: &Rules) {
    for side in [Side::Left, Side::Right] {
        clear_opponents(world, players, other(side), rules);
    }
}

/// The off-field spot of a player moved off after a foul, or by the trainer's `repos`
/// (§5.5): x = ∓0.6·(7 − unum) on its own side, y = ±10.5 on the side away from the ball,
/// standing and facing the field.
pub fn repos(world: &mut World, players: &[Player], p: &Player, rules: &Rules) {
    let ball_y = world.ball_position().y;
    let y = if ball_y > 0.0 { -10.5 } else { 10.5 };
    let x = own_sign(p.side) * 0.6 * (7 - p.unum) as f64;
    let (x, y) = safe_spot(world, players, p, x, y, rules);
    world.place_standing(p.robot, x, y, if y > 0.0 { 180.0 } else { 0.0 });
}
