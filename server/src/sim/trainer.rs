//! Trainer commands from the monitor port (§6.2): the game (kickOff, playMode, dropBall,
//! ball, time, score), robots (agent pos/move, kill, repos) and the Spark-RS extensions
//! `setJoints` and `groundTruth`.

use spark_protocol::agent::Side;
use spark_protocol::trainer::{Selection, Target, Team, TrainerCommand};
use tracing::{debug, info};

use super::Sim;
use crate::client_warn;
use crate::net::ClientId;
use crate::warnings::kind::TRAINER;
use crate::world::RobotId;

fn side_of(team: Team) -> Option<Side> {
    match team {
        Team::Left => Some(Side::Left),
        Team::Right => Some(Side::Right),
        Team::None => None,
    }
}

/// Whether a registration matches a target, each given part of which must match.
fn matches(target: &Target, registration: Option<(Side, i64)>) -> bool {
    if target.team.is_none() && target.unum.is_none() {
        return true;
    }
    let Some((side, unum)) = registration else {
        return false;
    };
    target.team.is_none_or(|t| side_of(t) == Some(side)) && target.unum.is_none_or(|u| u == unum)
}

impl Sim {
    /// Runs one trainer command (in the apply phase, before the agents' commands).
    pub(super) fn trainer(&mut self, monitor: ClientId, command: TrainerCommand) {
        match command {
            TrainerCommand::Agent(cmd) => {
                let Some((team, unum)) = cmd.target.both() else {
                    // SimSpark: without team and number, pos/move are ignored and the selected
                    // player is moved 2.5 m back (§6.2).
                    self.move_selected_back(monitor);
                    return;
                };
                let Some(robot) = self.robot_of(team, unum) else {
                    client_warn!(
                        TRAINER,
                        "monitor {monitor}: no robot {team} {unum}, agent command ignored"
                    );
                    return;
                };
                if let Some(pos) = cmd.pos {
                    self.world.translate_torso(robot, pos);
                }
                if let Some(m) = cmd.move_to {
                    self.world.move_torso(robot, m.pos, m.rot);
                }
                if cmd.battery.is_some() || cmd.temperature.is_some() {
                    debug!("monitor {monitor}: battery/temperature have no effect on the Nao");
                }
            }
            TrainerCommand::SetJoints(j) => {
                let radians: Vec<(&str, f64)> = j
                    .angles
                    .iter()
                    .map(|(n, deg)| (n.as_str(), deg.to_radians()))
                    .collect();
                let mut any = false;
                for a in self.agents.values_mut() {
                    let Some(robot) = a.robot.filter(|_| !a.closed) else {
                        continue;
                    };
                    if !matches(&j.target, a.registration) {
                        continue;
                    }
                    any = true;
                    let torso = j.torso.map(|[w, x, y, z]| {
                        nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
                            w, x, y, z,
                        ))
                    });
                    if let Err(e) = self.world.set_pose(robot, &radians, j.standing, torso) {
                        client_warn!(
                            TRAINER,
                            "monitor {monitor}: setJoints for agent {} refused: {e}",
                            a.id
                        );
                    }
                }
                if !any {
                    client_warn!(
                        TRAINER,
                        "monitor {monitor}: setJoints matches no robot, ignored"
                    );
                }
            }
            TrainerCommand::GroundTruth { target, enable } => {
                if target.team.is_none() && target.unum.is_none() {
                    self.ground_truth_all = enable;
                }
                for a in self.agents.values_mut() {
                    if matches(&target, a.registration) {
                        a.ground_truth = enable;
                    }
                }
            }
            TrainerCommand::Kill(target) => {
                // Unlike SimSpark (§10.1 item 9) the connection is closed with the robot.
                let Some(who) = self.target_of(&target) else {
                    client_warn!(
                        TRAINER,
                        "monitor {monitor}: kill without a player (none selected), ignored"
                    );
                    return;
                };
                for a in self.agents.values_mut() {
                    if a.registration == Some(who) {
                        info!(
                            "monitor {monitor}: kill {:?} {}: agent {} disconnected",
                            who.0, who.1, a.id
                        );
                        a.close();
                    }
                }
            }
            TrainerCommand::Select(sel) => self.select(monitor, sel),
            TrainerCommand::KickOff(team) => {
                let side = side_of(team);
                self.game.kick_off(&mut self.world, side);
            }
            TrainerCommand::PlayMode(mode) => {
                self.game.trainer_play_mode(&mut self.world, mode);
            }
            TrainerCommand::DropBall => {
                let players = self.players();
                self.game.trainer_drop_ball(&mut self.world, &players);
            }
            TrainerCommand::Ball { pos, vel } => self.world.set_ball(pos, vel),
            TrainerCommand::Time(t) => {
                if t.is_finite() && t >= 0.0 {
                    self.game.set_time(t);
                } else {
                    client_warn!(
                        TRAINER,
                        "monitor {monitor}: time {t} refused (needs a finite T >= 0)"
                    );
                }
            }
            TrainerCommand::Score { left, right } => self.game.set_score(left, right),
            TrainerCommand::Repos(target) => {
                let players = self.players();
                let Some(p) = self
                    .target_of(&target)
                    .and_then(|w| players.iter().find(|p| (p.side, p.unum) == w))
                else {
                    client_warn!(
                        TRAINER,
                        "monitor {monitor}: repos names no robot (or none is selected), ignored"
                    );
                    return;
                };
                crate::game::place::repos(&mut self.world, &players, p, self.game.rules());
            }
            // Already acted on when it arrived (see `Sim::handle`).
            TrainerCommand::KillSim => self.stop = true,
            // Ack is answered when it arrives (see `Sim::handle`).
            TrainerCommand::Init
            | TrainerCommand::GetAck
            | TrainerCommand::Ack(_)
            | TrainerCommand::RequestFullState => {}
            other => {
                info!("monitor {monitor}: {other} is not supported yet, ignored");
            }
        }
    }

    /// The player a command names: its team and number, or without both the selected one.
    fn target_of(&self, target: &Target) -> Option<(Side, i64)> {
        match (target.team, target.unum) {
            (Some(t), Some(u)) => side_of(t).map(|s| (s, u)),
            (None, None) => self.game.selected,
            _ => None,
        }
    }

    /// `(select ...)`: a player by team and number, the next one, or none.
    fn select(&mut self, monitor: ClientId, sel: Selection) {
        let mut all: Vec<(Side, i64)> = self.players().iter().map(|p| (p.side, p.unum)).collect();
        all.sort_by_key(|(s, u)| (matches!(s, Side::Right), *u));
        self.game.selected = match sel {
            Selection::Player { team, unum } => {
                let want = side_of(team).map(|s| (s, unum));
                if want.is_none_or(|w| !all.contains(&w)) {
                    client_warn!(
                        TRAINER,
                        "monitor {monitor}: select {team} {unum}: no such player"
                    );
                }
                want.filter(|w| all.contains(w))
            }
            Selection::Next => {
                let at = self
                    .game
                    .selected
                    .and_then(|s| all.iter().position(|p| *p == s));
                match at {
                    Some(i) => all.get((i + 1) % all.len().max(1)).copied(),
                    None => all.first().copied(),
                }
            }
            Selection::Clear => None,
        };
    }

    /// `(agent ...)` without team and number: the selected player 2.5 m towards its own
    /// goal, or 2.5 m towards the long axis if that would put it behind its goal line.
    fn move_selected_back(&mut self, monitor: ClientId) {
        let players = self.players();
        let Some(p) = self
            .game
            .selected
            .and_then(|w| players.iter().find(|p| (p.side, p.unum) == w))
        else {
            client_warn!(
                TRAINER,
                "monitor {monitor}: agent command without a player and none selected, ignored"
            );
            return;
        };
        let rules = *self.game.rules();
        let t = self.world.torso_pose(p.robot).translation.vector;
        let d = rules.free_kick_move_dist;
        let x = t.x + crate::game::own_sign(p.side) * d;
        let (x, y) = if x.abs() <= rules.half_length() {
            (x, t.y)
        } else {
            (t.x, if t.y > 0.0 { t.y - d } else { t.y + d })
        };
        crate::game::place::move_player(&mut self.world, &players, p, x, y, &rules);
    }

    fn robot_of(&self, team: Team, unum: i64) -> Option<RobotId> {
        let side = side_of(team)?;
        self.agents
            .values()
            .find(|a| !a.closed && a.registration == Some((side, unum)))
            .and_then(|a| a.robot)
    }
}
