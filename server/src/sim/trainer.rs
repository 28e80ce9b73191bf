//! Trainer commands from the monitor port (§6.2): the game (kickOff, playMode, dropBall,
//! ball, time, score), robots (agent pos/move, kill, repos) and the Spark-RS extensions
//! `setJoints` and `groundTruth`.

use spark_protocol::agent::Side;
use spark_protocol::trainer::{Target, Team, TrainerCommand};
use tracing::{debug, info, warn};

use super::Sim;
use crate::net::ClientId;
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
                    warn!(
                        "monitor {monitor}: {} without (team) and (unum) (moving the selected players) is not supported, ignored",
                        TrainerCommand::Agent(cmd)
                    );
                    return;
                };
                let Some(robot) = self.robot_of(team, unum) else {
                    warn!("monitor {monitor}: no robot {team} {unum}, agent command ignored");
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
                    if let Err(e) = self.world.set_joint_angles(robot, &radians, j.standing) {
                        warn!(
                            "monitor {monitor}: setJoints for agent {} refused: {e}",
                            a.id
                        );
                    }
                }
                if !any {
                    warn!("monitor {monitor}: setJoints matches no robot, ignored");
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
                let Some((team, unum)) = target.both() else {
                    warn!(
                        "monitor {monitor}: kill of the selected player is not supported, ignored"
                    );
                    return;
                };
                let side = side_of(team);
                for a in self.agents.values_mut() {
                    if side.is_some() && a.registration == side.map(|s| (s, unum)) {
                        info!(
                            "monitor {monitor}: kill {team} {unum}: agent {} disconnected",
                            a.id
                        );
                        a.close();
                    }
                }
            }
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
                    warn!("monitor {monitor}: time {t} refused (needs a finite T >= 0)");
                }
            }
            TrainerCommand::Score { left, right } => self.game.set_score(left, right),
            TrainerCommand::Repos(target) => {
                let Some((team, unum)) = target.both() else {
                    warn!(
                        "monitor {monitor}: repos of the selected player is not supported, ignored"
                    );
                    return;
                };
                let players = self.players();
                let Some(p) = side_of(team)
                    .and_then(|s| players.iter().find(|p| (p.side, p.unum) == (s, unum)))
                else {
                    warn!("monitor {monitor}: no robot {team} {unum}, repos ignored");
                    return;
                };
                crate::game::place::repos(&mut self.world, &players, p, self.game.rules());
            }
            // Already acted on when it arrived (see `Sim::handle`).
            TrainerCommand::KillSim => self.stop = true,
            TrainerCommand::Init | TrainerCommand::GetAck | TrainerCommand::RequestFullState => {}
            other => {
                info!("monitor {monitor}: {other} is not supported yet, ignored");
            }
        }
    }

    fn robot_of(&self, team: Team, unum: i64) -> Option<RobotId> {
        let side = side_of(team)?;
        self.agents
            .values()
            .find(|a| !a.closed && a.registration == Some((side, unum)))
            .and_then(|a| a.robot)
    }
}
