//! The charging foul (§5.5): of two opponents in contact, one running into the other rather
//! than playing the ball is held up and moved off the field.
//!
//! SimSpark's rule is spread over many parameters (§5.1); this is an interpretation of the
//! facts sheet's description, with its thresholds:
//!
//! * velocities are 3-cycle averages of the torso's ground position;
//! * a charger moves at least 0.4 m/s, at least 0.2 m/s of it towards the opponent;
//! * within 1 m of the ball it is playing the ball (no charge) if it moves within 30° of the
//!   ball's direction, is 0.05 m closer to the ball than the opponent, or heads 15° more at
//!   the ball than at the opponent;
//! * no foul when both are judged charging, the charger is a goalie in its own area, either
//!   touched the ball within the last second (immunity), the contact (the torsos' midpoint) is
//!   within 0.1 m of the ball, either was moved by the server (a jump of the torso) within the
//!   last second, or either is not standing (torso below 0.25 m);
//! * the charge has to last 0.2 s of consecutive charging contact.

use std::collections::{BTreeMap, VecDeque};

use nalgebra::Vector2;
use spark_protocol::monitor::FoulType;
use tracing::debug;

use super::{Game, Player, index, own_sign};
use crate::world::World;

/// Cycles the velocity is averaged over.
const AVERAGE: usize = 3;
/// A torso moving further than this in one cycle was moved by the server, m.
const JUMP: f64 = 0.3;
/// Torso height below which a robot is not standing, m.
const NOT_STANDING_Z: f64 = 0.25;

/// One player's movement and charging history.
#[derive(Debug, Clone, Default)]
struct Track {
    positions: VecDeque<Vector2<f64>>,
    height: f64,
    moved_at: Option<f64>,
    ball_at: Option<f64>,
    charging_for: f64,
}

impl Track {
    fn velocity(&self, dt: f64) -> Vector2<f64> {
        match (self.positions.front(), self.positions.back()) {
            (Some(a), Some(b)) if self.positions.len() > 1 => {
                (b - a) / (dt * (self.positions.len() - 1) as f64)
            }
            _ => Vector2::zeros(),
        }
    }

    fn position(&self) -> Vector2<f64> {
        self.positions
            .back()
            .copied()
            .unwrap_or_else(Vector2::zeros)
    }
}

/// Movement history of every player.
#[derive(Debug, Clone, Default)]
pub struct Charging {
    tracks: BTreeMap<(u8, i64), Track>,
}

fn key(p: &Player) -> (u8, i64) {
    (index(p.side) as u8, p.unum)
}

fn angle_deg(a: Vector2<f64>, b: Vector2<f64>) -> f64 {
    if a.norm() < 1e-9 || b.norm() < 1e-9 {
        return 180.0;
    }
    (a.dot(&b) / (a.norm() * b.norm()))
        .clamp(-1.0, 1.0)
        .acos()
        .to_degrees()
}

impl Game {
    /// One cycle of the charging rule (players in a fixed order).
    pub(crate) fn charging(&mut self, world: &mut World, players: &[Player], dt: f64) {
        let now = self.clock;
        let live: Vec<(u8, i64)> = players.iter().map(key).collect();
        self.charge.tracks.retain(|k, _| live.contains(k));
        for p in players {
            let t = world.torso_pose(p.robot).translation.vector;
            let tr = self.charge.tracks.entry(key(p)).or_default();
            let here = Vector2::new(t.x, t.y);
            if tr
                .positions
                .back()
                .is_some_and(|last| (here - last).norm() > JUMP)
            {
                tr.moved_at = Some(now);
                tr.positions.clear();
            }
            tr.positions.push_back(here);
            while tr.positions.len() > AVERAGE + 1 {
                tr.positions.pop_front();
            }
            tr.height = t.z;
            if world.ball_touchers().contains(&p.robot) {
                tr.ball_at = Some(now);
            }
        }
        if !self.rules.use_charging {
            return;
        }
        let b = world.ball_position();
        let ball = Vector2::new(b.x, b.y);
        let contacts = world.robot_contacts().to_vec();
        let find = |r| players.iter().find(|p| p.robot == r).copied();
        let mut charging_now: Vec<(u8, i64)> = Vec::new();
        let mut chargers: Vec<Player> = Vec::new();
        for (ra, rb) in contacts {
            let (Some(a), Some(b)) = (find(ra), find(rb)) else {
                continue;
            };
            if a.side == b.side {
                continue;
            }
            let ca = self.charges(&a, &b, ball, now, dt);
            let cb = self.charges(&b, &a, ball, now, dt);
            match (ca, cb) {
                (true, false) => charging_now.push(key(&a)),
                (false, true) => charging_now.push(key(&b)),
                _ => {}
            }
        }
        for p in players {
            let Some(tr) = self.charge.tracks.get_mut(&key(p)) else {
                continue;
            };
            if charging_now.contains(&key(p)) {
                tr.charging_for += dt;
                if tr.charging_for >= self.rules.charging_collision_min_time {
                    tr.charging_for = 0.0;
                    chargers.push(*p);
                }
            } else {
                tr.charging_for = 0.0;
            }
        }
        for p in chargers {
            debug!("charging by {:?} {}", p.side, p.unum);
            self.hold(&p, FoulType::Charging);
        }
    }

    /// Whether `c` charges `v` this cycle (see the module doc).
    fn charges(&self, c: &Player, v: &Player, ball: Vector2<f64>, now: f64, dt: f64) -> bool {
        let r = &self.rules;
        let (Some(tc), Some(tv)) = (
            self.charge.tracks.get(&key(c)),
            self.charge.tracks.get(&key(v)),
        ) else {
            return false;
        };
        let recent = |t: Option<f64>| t.is_some_and(|t| now - t < r.charging_immunity_time);
        if tc.height < NOT_STANDING_Z || tv.height < NOT_STANDING_Z {
            return false;
        }
        if recent(tc.moved_at) || recent(tv.moved_at) || recent(tc.ball_at) || recent(tv.ball_at) {
            return false;
        }
        let (pc, pv) = (tc.position(), tv.position());
        if c.unum == 1 && r.in_penalty_area(own_sign(c.side), pc.x, pc.y) {
            return false;
        }
        if ((pc + pv) / 2.0 - ball).norm() < r.charging_min_coll_ball_dist {
            return false;
        }
        let vel = tc.velocity(dt);
        if vel.norm() < r.charging_min_speed {
            return false;
        }
        let to_v = pv - pc;
        if to_v.norm() < 1e-9 {
            return false;
        }
        let closing = vel.dot(&(to_v / to_v.norm()));
        if closing < r.charging_min_collision_speed {
            return false;
        }
        if (pc - ball).norm() < r.charging_max_ball_rules_dist {
            let to_ball = ball - pc;
            let (a_ball, a_opp) = (angle_deg(vel, to_ball), angle_deg(vel, to_v));
            let closer = (pv - ball).norm() - (pc - ball).norm() >= r.charging_min_delta_dist;
            if a_ball < r.charging_min_ball_speed_angle
                || closer
                || a_opp - a_ball >= r.charging_min_delta_ang
            {
                return false;
            }
        }
        true
    }
}
