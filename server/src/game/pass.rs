//! Pass mode (§5.6): `(pass)` from an agent near a slow ball with no opponent close gives its
//! team a few seconds without opponents near the ball; afterwards the team cannot score for a
//! while unless the ball left the area and two teammates touched it.

use std::collections::BTreeSet;

use nalgebra::Vector2;
use spark_protocol::PlayMode;
use spark_protocol::agent::Side;
use tracing::{debug, info};

use super::{Game, Player, index, other, own_sign};
use crate::world::World;

/// The scoring restriction after a team's pass mode.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct ScoreWait {
    /// Game time until which the team cannot score.
    pub(crate) until: f64,
    /// Where the ball was when pass mode started.
    pub(crate) ball_at: Vector2<f64>,
    /// The ball has left the pass-mode circle since.
    pub(crate) left_circle: bool,
    /// Teammates who touched the ball since.
    pub(crate) touchers: BTreeSet<i64>,
}

/// Pass-mode bookkeeping per team.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct PassState {
    /// Game time the team's last pass mode started.
    pub(crate) last: [Option<f64>; 2],
    /// The active scoring restrictions.
    pub(crate) wait: [Option<ScoreWait>; 2],
}

/// Why a `(pass)` was refused.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum PassRefused {
    /// Not in PlayOn.
    #[error("not in PlayOn")]
    NotPlayOn,
    /// The team was in pass mode too recently.
    #[error("pass mode was used within the retry wait")]
    TooSoon,
    /// The ball is moving.
    #[error("the ball is moving")]
    BallMoving,
    /// The requester is too far from the ball.
    #[error("too far from the ball")]
    TooFar,
    /// An opponent is near the ball.
    #[error("an opponent is near the ball")]
    OpponentNear,
    /// A teammate is touching the ball.
    #[error("a teammate touches the ball")]
    TeammateTouching,
}

impl Game {
    /// An agent's `(pass)` (§5.6): pass mode for its team if every condition holds.
    pub fn request_pass(
        &mut self,
        world: &World,
        players: &[Player],
        who: &Player,
    ) -> Result<(), PassRefused> {
        let r = &self.rules;
        if self.mode != PlayMode::PlayOn {
            return Err(PassRefused::NotPlayOn);
        }
        if self.pass.last[index(who.side)]
            .is_some_and(|t| self.time - t < r.pass_mode_retry_wait_time + r.pass_mode_duration)
        {
            return Err(PassRefused::TooSoon);
        }
        if world.ball_velocity().norm() > r.pass_mode_max_ball_speed {
            return Err(PassRefused::BallMoving);
        }
        let b = world.ball_position();
        let ball = Vector2::new(b.x, b.y);
        let dist = |p: &Player| {
            let t = world.torso_pose(p.robot).translation.vector;
            (Vector2::new(t.x, t.y) - ball).norm()
        };
        if dist(who) > r.pass_mode_max_ball_dist {
            return Err(PassRefused::TooFar);
        }
        if players
            .iter()
            .any(|p| p.side != who.side && dist(p) < r.pass_mode_min_opp_ball_dist)
        {
            return Err(PassRefused::OpponentNear);
        }
        if world
            .ball_touchers()
            .iter()
            .any(|t| players.iter().any(|p| p.robot == *t && p.side == who.side))
        {
            return Err(PassRefused::TeammateTouching);
        }
        info!("pass mode for {:?} (player {})", who.side, who.unum);
        self.pass.last[index(who.side)] = Some(self.time);
        self.pass.wait[index(who.side)] = Some(ScoreWait {
            until: self.time + r.pass_mode_duration + r.pass_mode_score_wait_time,
            ball_at: ball,
            left_circle: false,
            touchers: BTreeSet::new(),
        });
        self.set_mode(super::place::mode_for(PlayMode::PassLeft, who.side));
        Ok(())
    }

    /// While in pass mode: opponents are kept 1.1 m from the ball.
    pub(crate) fn pass_keep_opponents_away(&mut self, world: &mut World, players: &[Player]) {
        let Some(team) = super::place::kicking_side(self.mode) else {
            return;
        };
        let b = world.ball_position();
        let ball = Vector2::new(b.x, b.y);
        let keep = self.rules.pass_mode_min_opp_ball_dist + 0.1;
        for p in players.iter().filter(|p| p.side == other(team)) {
            let t = world.torso_pose(p.robot).translation.vector;
            let d = Vector2::new(t.x, t.y) - ball;
            if d.norm() < keep {
                let dir = if d.norm() > 1e-6 {
                    d / d.norm()
                } else {
                    Vector2::new(own_sign(p.side), 0.0)
                };
                let to = ball + dir * keep;
                world.translate_torso(p.robot, [to.x, to.y, t.z]);
            }
        }
    }

    /// Updates the scoring restrictions with this cycle's touches and ball position.
    pub(crate) fn pass_touches(&mut self, world: &World, touchers: &[Player]) {
        let b = world.ball_position();
        let ball = Vector2::new(b.x, b.y);
        let radius = self.rules.pass_mode_min_opp_ball_dist;
        let time = self.time;
        for side in [Side::Left, Side::Right] {
            let slot = &mut self.pass.wait[index(side)];
            let Some(w) = slot.as_mut() else {
                continue;
            };
            if (ball - w.ball_at).norm() > radius {
                w.left_circle = true;
            }
            for t in touchers.iter().filter(|t| t.side == side) {
                w.touchers.insert(t.unum);
            }
            if time >= w.until || (w.left_circle && w.touchers.len() >= 2) {
                debug!("pass-mode scoring wait of {side:?} over");
                *slot = None;
            }
        }
    }

    /// Whether `side` may not score now because of its pass mode.
    pub(crate) fn pass_score_blocked(&self, side: Side) -> bool {
        self.pass.wait[index(side)]
            .as_ref()
            .is_some_and(|w| self.time < w.until)
    }

    /// Seconds left of each team's scoring wait (for the monitors), only in PlayOn.
    pub fn pass_score_wait(&self) -> [Option<f64>; 2] {
        let left = |s: Side| {
            self.pass.wait[index(s)]
                .as_ref()
                .map(|w| (w.until - self.time).max(0.0))
        };
        if self.mode == PlayMode::PlayOn {
            [left(Side::Left), left(Side::Right)]
        } else {
            [None, None]
        }
    }
}
