//! Fouls (§5.5, only while the game is not paused): robots that cannot get up (not standing /
//! on the ground too long), illegal defence (too many players in the own penalty area) and
//! touching (a touch group larger than two), with the records monitors are sent.
//!
//! Differences from SimSpark: players are evaluated in a fixed order (team, number) instead of
//! a random one, so runs are reproducible. Charging is [`super::charging`], the
//! self-collision rule [`super::selfcol`].

use std::collections::BTreeMap;

use nalgebra::Vector2;
use spark_protocol::agent::Side;
use spark_protocol::monitor::FoulType;
use tracing::info;

use super::{Game, Player, index, other, own_sign, place};
use crate::world::World;

/// Torso height below which a robot is "not standing", m.
const NOT_STANDING_Z: f64 = 0.25;
/// Torso height below which a robot is "on the ground", m.
const GROUND_Z: f64 = 0.15;
/// Not-standing time is counted only while |y| is below this, m.
const COUNT_MAX_Y: f64 = 10.1;
/// Upright this long resets the not-standing counter, s.
const UPRIGHT_RESET: f64 = 0.5;
/// Foul records kept for monitors, s of simulated time.
const RECORD_KEEP: f64 = 1.0;

/// One foul as monitors get it: `(foul INDEX TYPE TEAM UNUM)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FoulRecord {
    /// Running index from 1.
    pub index: i64,
    /// Kind.
    pub kind: FoulType,
    /// Offending team.
    pub side: Side,
    /// Offending player.
    pub unum: i64,
    /// Referee clock when it was recorded, s.
    pub at: f64,
}

/// Per-player foul state.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct PlayerState {
    not_standing: f64,
    ground: f64,
    upright: f64,
    in_area: bool,
    touching: bool,
    /// Held up after an incapable or charging foul: cycles held so far, and the foul.
    held: Option<(u32, FoulType)>,
}

/// The fouls' bookkeeping.
#[derive(Debug, Clone, Default)]
pub struct Fouls {
    players: BTreeMap<(u8, i64), PlayerState>,
    records: Vec<FoulRecord>,
    next_index: i64,
}

fn key(p: &Player) -> (u8, i64) {
    (index(p.side) as u8, p.unum)
}

impl Fouls {
    pub(crate) fn record(&mut self, kind: FoulType, p: &Player, at: f64) {
        self.next_index += 1;
        // A held foul is recorded every cycle (as SimSpark does); log it once.
        let repeat = self
            .records
            .iter()
            .any(|r| (r.kind, r.side, r.unum) == (kind, p.side, p.unum));
        if !repeat {
            info!("foul {:?} by {:?} {}", kind, p.side, p.unum);
        }
        self.records.push(FoulRecord {
            index: self.next_index,
            kind,
            side: p.side,
            unum: p.unum,
            at,
        });
    }

    /// Foul records of the last second, oldest first.
    pub fn recent(&self) -> &[FoulRecord] {
        &self.records
    }
}

impl Game {
    /// Foul records of the last second of simulated time, oldest first.
    pub fn recent_fouls(&self) -> &[FoulRecord] {
        self.fouls.recent()
    }

    /// One cycle of the foul rules.
    pub(crate) fn fouls_update(&mut self, world: &mut World, players: &[Player], dt: f64) {
        let now = self.clock;
        self.fouls.records.retain(|r| now - r.at <= RECORD_KEEP);
        let live: Vec<(u8, i64)> = players.iter().map(key).collect();
        self.fouls.players.retain(|k, _| live.contains(k));
        let mut ordered = players.to_vec();
        ordered.sort_by_key(key);
        self.charging(world, &ordered, dt);
        for p in &ordered {
            self.incapable(world, players, p, dt);
        }
        for side in [Side::Left, Side::Right] {
            self.illegal_defence(world, players, side);
        }
        self.touching(world, players);
    }

    /// Starts the "hold, then move off the field" penalty for `p` (unless it is held already).
    pub(crate) fn hold(&mut self, p: &Player, kind: FoulType) {
        let st = self.fouls.players.entry(key(p)).or_default();
        if st.held.is_none() {
            st.held = Some((0, kind));
        }
    }

    /// Not standing / on the ground too long: held up, then moved off the field.
    fn incapable(&mut self, world: &mut World, players: &[Player], p: &Player, dt: f64) {
        let r = &self.rules;
        let goalie = p.unum == 1;
        let now = self.clock;
        let t = world.torso_pose(p.robot).translation.vector;
        let st = self.fouls.players.entry(key(p)).or_default();
        if let Some((n, kind)) = st.held {
            if n as f64 * dt >= r.foul_hold_time {
                st.held = None;
                st.not_standing = 0.0;
                st.ground = 0.0;
                place::repos(world, players, p, r);
            } else {
                st.held = Some((n + 1, kind));
                world.translate_torso(p.robot, [t.x, t.y, 1.0 + 0.01 * n as f64]);
                self.fouls.record(kind, p, now);
            }
            return;
        }
        if t.z < NOT_STANDING_Z {
            if t.y.abs() < COUNT_MAX_Y {
                st.not_standing += dt;
            }
            st.upright = 0.0;
        } else {
            st.upright += dt;
            if st.upright > UPRIGHT_RESET {
                st.not_standing = 0.0;
            }
        }
        if t.z < GROUND_Z {
            st.ground += dt;
        } else {
            st.ground = 0.0;
        }
        let (ns_max, g_max) = if goalie {
            (r.goalie_not_standing_max_time, r.goalie_ground_max_time)
        } else {
            (r.not_standing_max_time, r.ground_max_time)
        };
        if st.not_standing > ns_max || st.ground > g_max {
            st.held = Some((0, FoulType::Incapable));
        }
    }

    /// More than three players of `side` in their own penalty area.
    fn illegal_defence(&mut self, world: &mut World, players: &[Player], side: Side) {
        let sign = own_sign(side);
        let mut inside: Vec<(Player, f64, bool)> = Vec::new();
        for p in players.iter().filter(|p| p.side == side) {
            let t = world.torso_pose(p.robot).translation.vector;
            let now_in = self.rules.in_penalty_area(sign, t.x, t.y);
            let st = self.fouls.players.entry(key(p)).or_default();
            let was_in = st.in_area;
            st.in_area = now_in;
            if now_in {
                let d = (Vector2::new(t.x, t.y)
                    - Vector2::new(sign * self.rules.half_length(), 0.0))
                .norm();
                inside.push((*p, d, !was_in));
            }
        }
        if inside.len() <= self.rules.max_players_inside_own_area {
            return;
        }
        let newcomer = inside.iter().find(|(p, _, new)| *new && p.unum != 1);
        let culprit = match newcomer {
            Some((p, _, _)) => Some(*p),
            None => {
                inside.sort_by(|a, b| a.1.total_cmp(&b.1));
                inside
                    .iter()
                    .filter(|(p, _, _)| p.unum != 1)
                    .nth(self.rules.max_players_inside_own_area.saturating_sub(1))
                    .map(|(p, _, _)| *p)
            }
        };
        let Some(p) = culprit else {
            return;
        };
        let now = self.clock;
        self.fouls.record(FoulType::IllegalDefence, &p, now);
        let t = world.torso_pose(p.robot).translation.vector;
        let margin = self.rules.agent_radius;
        let front = sign * (self.rules.penalty_front() - margin);
        let side_y = self.rules.penalty_half_width() + margin;
        // The nearest edge: the front line or the side line on the robot's y side.
        let to_front = (t.x - sign * self.rules.penalty_front()).abs();
        let to_side = side_y - margin - t.y.abs();
        let (x, y) = if to_front <= to_side {
            (front, t.y)
        } else {
            (t.x, if t.y < 0.0 { -side_y } else { side_y })
        };
        let z = t.z;
        world.translate_torso(p.robot, [x, y, z]);
        if let Some(st) = self.fouls.players.get_mut(&key(&p)) {
            st.in_area = false;
        }
    }

    /// Touch groups (robots in contact, transitively) larger than the limit: the last robot
    /// to join is pushed one agent radius away from the group's centre.
    fn touching(&mut self, world: &mut World, players: &[Player]) {
        let contacts = world.robot_contacts().to_vec();
        let idx = |r| players.iter().position(|p| p.robot == r);
        let mut group: Vec<usize> = (0..players.len()).collect();
        fn find(g: &mut [usize], i: usize) -> usize {
            let mut i = i;
            while g[i] != i {
                g[i] = g[g[i]];
                i = g[i];
            }
            i
        }
        let mut touching = vec![false; players.len()];
        for (a, b) in contacts {
            let (Some(a), Some(b)) = (idx(a), idx(b)) else {
                continue;
            };
            touching[a] = true;
            touching[b] = true;
            let (ra, rb) = (find(&mut group, a), find(&mut group, b));
            group[ra.max(rb)] = ra.min(rb);
        }
        let mut members: BTreeMap<usize, Vec<usize>> = BTreeMap::new();
        for i in 0..players.len() {
            let root = find(&mut group, i);
            members.entry(root).or_default().push(i);
        }
        let was: Vec<bool> = players
            .iter()
            .map(|p| self.fouls.players.get(&key(p)).is_some_and(|s| s.touching))
            .collect();
        for (i, p) in players.iter().enumerate() {
            self.fouls.players.entry(key(p)).or_default().touching = touching[i];
        }
        for m in members.values() {
            if m.len() <= self.rules.max_touch_group_size {
                continue;
            }
            let Some(&joiner) = m.iter().rev().find(|&&i| !was[i]) else {
                continue;
            };
            let j = players[joiner];
            let mates = m.iter().filter(|&&i| players[i].side == j.side).count();
            let culprit = if j.unum == 1 || mates * 2 < m.len() {
                // A goalie joining, or joining an opponents' majority: someone else goes.
                let want = if j.unum == 1 { j.side } else { other(j.side) };
                m.iter()
                    .map(|&i| players[i])
                    .find(|p| p.side == want && p.robot != j.robot && p.unum != 1)
                    .unwrap_or(j)
            } else {
                j
            };
            let centre = m
                .iter()
                .map(|&i| {
                    let t = world.torso_pose(players[i].robot).translation.vector;
                    Vector2::new(t.x, t.y)
                })
                .sum::<Vector2<f64>>()
                / m.len() as f64;
            let t = world.torso_pose(culprit.robot).translation.vector;
            let d = Vector2::new(t.x, t.y) - centre;
            let dir = if d.norm() > 1e-6 {
                d / d.norm()
            } else {
                Vector2::new(own_sign(culprit.side), 0.0)
            };
            let to = Vector2::new(t.x, t.y) + dir * self.rules.agent_radius;
            let now = self.clock;
            self.fouls.record(FoulType::Touching, &culprit, now);
            let (x, y) = place::safe_spot(world, players, &culprit, to.x, to.y, &self.rules);
            world.translate_torso(culprit.robot, [x, y, t.z]);
        }
    }
}
