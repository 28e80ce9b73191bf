//! The automated referee (§5.5), run once per cycle after the physics step.

use nalgebra::{Vector2, Vector3};
use spark_protocol::PlayMode;
use spark_protocol::agent::Side;
use tracing::info;

use super::place::{self, is_direct, kicking_side, mode_for};
use super::{Game, Kick, Player, Touch, other, own_sign};
use crate::world::World;

/// A touch at a set piece counts only this long after the mode change, s (§5.5: the pause
/// plus 0.03 s).
const TOUCH_GRACE: f64 = 0.03;
/// The kick taker may keep contact this long after the kick, s.
const DOUBLE_TOUCH_GRACE: f64 = 0.1;

impl Game {
    /// One cycle of the referee, `dt` seconds after the last. Nothing happens while no player
    /// is registered (SimSpark's referee waits for agents).
    pub fn update(&mut self, world: &mut World, players: &[Player], dt: f64) {
        self.players = players.len();
        if players.is_empty() {
            return;
        }
        self.clock += dt;
        self.since += dt;
        if !matches!(self.mode, PlayMode::BeforeKickOff | PlayMode::GameOver) {
            self.time += dt;
        }
        let touchers: Vec<Player> = world
            .ball_touchers()
            .iter()
            .filter_map(|r| players.iter().find(|p| p.robot == *r).copied())
            .collect();
        match self.mode {
            PlayMode::BeforeKickOff => self.before_kick_off(world, players),
            PlayMode::KickOffLeft | PlayMode::KickOffRight => {
                self.kick_off_mode(world, players, &touchers)
            }
            PlayMode::PlayOn => self.play_on(world, players, &touchers),
            PlayMode::GoalLeft | PlayMode::GoalRight => self.goal_pause(world, players),
            PlayMode::PassLeft | PlayMode::PassRight => self.pass_mode(world, players, &touchers),
            PlayMode::GameOver => {}
            m if place::is_set_piece(m) => self.set_piece(world, players, &touchers),
            _ => self.play_on(world, players, &touchers),
        }
        if !self.paused() {
            self.fouls_update(world, players, dt);
        }
        self.self_collision_rule(world, players);
        self.halves(world);
    }

    /// Half time and game over.
    fn halves(&mut self, world: &mut World) {
        let half = self.rules.half_time;
        if self.mode == PlayMode::GameOver {
            return;
        }
        if self.half == 1 && self.time >= half {
            if self.rules.single_half_time {
                self.set_mode(PlayMode::GameOver);
            } else {
                info!("half time");
                self.half = 2;
                self.time = half;
                self.reset_kicks();
                world.place_ball([0.0, 0.0, self.rules.ball_radius]);
                self.set_mode(PlayMode::BeforeKickOff);
            }
        } else if self.half == 2 && self.time >= 2.0 * half {
            info!("game over {}:{}", self.score[0], self.score[1]);
            self.time = 2.0 * half;
            self.set_mode(PlayMode::GameOver);
        }
    }

    fn reset_kicks(&mut self) {
        self.clear_kicks();
        self.last_touch = None;
    }

    fn note_touch(&mut self, p: &Player) {
        self.last_touch = Some(Touch {
            side: p.side,
            unum: p.unum,
            time: self.time,
        });
    }

    /// BeforeKickOff: the ball is held at the centre and everybody kept in their own half.
    fn before_kick_off(&mut self, world: &mut World, players: &[Player]) {
        let r = self.rules.ball_radius;
        world.place_ball([0.0, 0.0, r]);
        place::clear_for_kick_off(world, players, None, &self.rules);
        if self.rules.automatic_kick_off && self.since >= self.rules.wait_before_kick_off {
            self.kick_off(world, None);
        }
    }

    /// KickOff_X: players cleared every cycle; the first touch starts play.
    fn kick_off_mode(&mut self, world: &mut World, players: &[Player], touchers: &[Player]) {
        let Some(kicker) = kicking_side(self.mode) else {
            return;
        };
        place::clear_for_kick_off(world, players, Some(kicker), &self.rules);
        if let Some(t) = touchers.first() {
            self.note_touch(t);
            let counted = self.players > 2;
            self.kick = counted.then_some(Kick {
                side: t.side,
                unum: t.unum,
                at: self.clock,
                indirect: true,
                released: false,
            });
            self.kick_off_restricted = counted.then_some(kicker);
            self.set_mode(PlayMode::PlayOn);
            return;
        }
        if self.since >= self.rules.drop_ball_time {
            self.drop_ball(world, players, Vector3::zeros());
        }
    }

    /// Goal_X: paused; after the pause the team that conceded kicks off.
    fn goal_pause(&mut self, world: &mut World, players: &[Player]) {
        let Some(scorer) = kicking_side(self.mode) else {
            return;
        };
        place::clear_for_kick_off(world, players, Some(other(scorer)), &self.rules);
        if self.since >= self.rules.goal_pause_time {
            self.kick_off(world, Some(other(scorer)));
        }
    }

    /// Touch bookkeeping in play: last toucher, the kick taker's double touch, the kick-off
    /// scoring restriction. Returns true if a double touch gave a free kick.
    fn play_touches(&mut self, world: &mut World, touchers: &[Player]) -> bool {
        self.pass_touches(world, touchers);
        let ball = world.ball_position();
        if let Some(k) = self.kick.as_mut()
            && self.clock - k.at > DOUBLE_TOUCH_GRACE
            && !touchers
                .iter()
                .any(|t| (t.side, t.unum) == (k.side, k.unum))
        {
            k.released = true;
        }
        for t in touchers {
            if let Some(k) = self.kick {
                if (t.side, t.unum) != (k.side, k.unum) {
                    self.kick = None;
                } else if k.released {
                    info!(
                        "double touch by {:?} {}: free kick for the opponents",
                        t.side, t.unum
                    );
                    self.note_touch(t);
                    let spot = place::out_of_penalty_area(&self.rules, ball.coords);
                    let mode = mode_for(PlayMode::FreeKickLeft, other(t.side));
                    self.start_piece(mode, spot);
                    return true;
                }
            }
            if let Some(k) = self.kick_off_restricted
                && (t.side != k
                    || Vector2::new(ball.x, ball.y).norm() > self.rules.free_kick_distance)
            {
                self.kick_off_restricted = None;
            }
            self.note_touch(t);
        }
        false
    }

    /// PlayOn: touches, goals, ball out.
    fn play_on(&mut self, world: &mut World, players: &[Player], touchers: &[Player]) {
        if self.play_touches(world, touchers) {
            return;
        }
        if self.check_goal(world) {
            return;
        }
        self.check_out(world, players);
    }

    /// pass_X: ends after its duration or at the first touch.
    fn pass_mode(&mut self, world: &mut World, players: &[Player], touchers: &[Player]) {
        self.pass_keep_opponents_away(world, players);
        if !touchers.is_empty() || self.since >= self.rules.pass_mode_duration {
            self.set_mode(PlayMode::PlayOn);
        }
        self.play_on(world, players, touchers);
    }

    /// Goal detection (§5.5 step 2): the goal sensor, or the whole ball past the goal line
    /// inside the mouth. Returns true if the mode changed.
    fn check_goal(&mut self, world: &mut World) -> bool {
        let r = self.rules.ball_radius;
        let b = world.ball_position();
        let half = self.rules.half_length();
        let analytic = (b.x.abs() >= half + r
            && b.x.abs() < half + 1.0
            && b.y.abs() < self.rules.goal_width / 2.0
            && b.z < self.rules.goal_height)
            .then(|| if b.x < 0.0 { Side::Left } else { Side::Right });
        let Some(goal_of) = world.goal_touched().or(analytic) else {
            return false;
        };
        let scorer = other(goal_of);
        let own_goal = self.last_touch.is_some_and(|t| t.side == goal_of);
        let from_kick = self.kick;
        if let Some(k) = from_kick
            && k.indirect
            && k.side == scorer
        {
            info!("goal straight from an indirect kick by {scorer:?}: goal kick");
            self.award(world, mode_for(PlayMode::GoalKickLeft, goal_of));
            return true;
        }
        if own_goal && from_kick.is_some_and(|k| k.side == goal_of) {
            info!("own goal straight from {goal_of:?}'s own kick: corner kick");
            self.award(world, mode_for(PlayMode::CornerKickLeft, scorer));
            return true;
        }
        if self.kick_off_restricted == Some(scorer) {
            info!("{scorer:?} scored from its kick-off too early: no goal");
            let m = if own_goal {
                mode_for(PlayMode::CornerKickLeft, scorer)
            } else {
                mode_for(PlayMode::GoalKickLeft, goal_of)
            };
            self.award(world, m);
            return true;
        }
        if self.pass_score_blocked(scorer) {
            info!("{scorer:?} scored within its pass-mode wait: goal kick");
            self.award(world, mode_for(PlayMode::GoalKickLeft, goal_of));
            return true;
        }
        info!("goal for {scorer:?}");
        self.score_goal(scorer);
        true
    }

    /// Starts set piece `mode` with the ball at its spot.
    fn award(&mut self, world: &World, mode: PlayMode) {
        let ball = world.ball_position().coords;
        let spot = place::spot(&self.rules, mode, ball, self.last_on_field);
        self.start_piece(mode, spot);
    }

    /// Ball out (§5.5 step 3).
    fn check_out(&mut self, world: &mut World, players: &[Player]) {
        let r = self.rules.ball_radius;
        let b = world.ball_position();
        let lx = self.rules.half_length() + r + 0.001;
        let ly = self.rules.half_width() + r + 0.001;
        if b.x.abs() < lx && b.y.abs() < ly {
            self.last_on_field = b.coords;
            return;
        }
        let Some(last) = self.last_touch else {
            return;
        };
        let _ = players;
        let mode = if b.x.abs() >= lx {
            let defender = if b.x < 0.0 { Side::Left } else { Side::Right };
            if last.side == defender {
                mode_for(PlayMode::CornerKickLeft, other(defender))
            } else {
                mode_for(PlayMode::GoalKickLeft, defender)
            }
        } else {
            mode_for(PlayMode::KickInLeft, other(last.side))
        };
        info!(
            "ball out at ({:.2}, {:.2}), last touched by {:?} {}: {}",
            b.x,
            b.y,
            last.side,
            last.unum,
            mode.name()
        );
        self.award(world, mode);
    }

    /// Kick-in, corner, goal kick, free kicks (§5.5 "Set pieces").
    fn set_piece(&mut self, world: &mut World, players: &[Player], touchers: &[Player]) {
        let Some(kicker) = kicking_side(self.mode) else {
            return;
        };
        let Some(mut piece) = self.piece else {
            let spot = place::spot(
                &self.rules,
                self.mode,
                world.ball_position().coords,
                self.last_on_field,
            );
            self.start_piece(self.mode, spot);
            return;
        };
        let goal_kick = matches!(self.mode, PlayMode::GoalKickLeft | PlayMode::GoalKickRight);
        if piece.taken {
            // A goal kick: play starts once the ball left the penalty area.
            let b = world.ball_position();
            if !self.rules.in_penalty_area(own_sign(kicker), b.x, b.y) {
                self.piece = None;
                self.set_mode(PlayMode::PlayOn);
            } else {
                for t in touchers {
                    self.note_touch(t);
                }
            }
            return;
        }
        let pause = self.rules.kick_in_pause_time;
        if self.since < pause {
            return;
        }
        let counted = self.since >= pause + TOUCH_GRACE;
        if let Some(t) = touchers.iter().find(|t| counted && t.side == kicker) {
            self.note_touch(t);
            let mode = self.mode;
            self.kick = Some(Kick {
                side: t.side,
                unum: t.unum,
                at: self.clock,
                indirect: !is_direct(mode),
                released: false,
            });
            if goal_kick {
                piece.taken = true;
                self.piece = Some(piece);
            } else {
                self.piece = None;
                self.set_mode(PlayMode::PlayOn);
            }
            return;
        }
        world.place_ball(piece.ball.into());
        if !piece.placed {
            piece.placed = true;
            self.piece = Some(piece);
            place::repel_kickers(world, kicker, players, &self.rules);
        }
        if goal_kick {
            place::clear_penalty_area(world, players, kicker, &self.rules);
        } else {
            place::clear_opponents(world, players, kicker, &self.rules);
        }
        if self.since >= self.rules.drop_ball_time {
            let at = piece.ball;
            self.drop_ball(world, players, at);
        }
    }

    /// Drop ball at `at` (§5.5): out of the penalty areas, within the side lines; players
    /// cleared from it; play on.
    pub fn drop_ball(&mut self, world: &mut World, players: &[Player], at: Vector3<f64>) {
        let r = self.rules.ball_radius;
        let mut at = place::out_of_penalty_area(&self.rules, at);
        at.x =
            at.x.clamp(-self.rules.half_length(), self.rules.half_length());
        at.y =
            at.y.clamp(-(self.rules.half_width() - r), self.rules.half_width() - r);
        at.z = r;
        info!("drop ball at ({:.2}, {:.2})", at.x, at.y);
        world.place_ball(at.into());
        self.last_on_field = at;
        place::clear_all(world, players, &self.rules);
        self.clear_kicks();
        self.set_mode(PlayMode::PlayOn);
    }
}
