//! Phase 3 of a cycle: everything that changes the world before the step, in a fixed order.

use spark_protocol::agent::{Command, Side};
use tracing::{debug, warn};

use super::{Agent, CYCLE, Sim};
use crate::game::Player;
use crate::warnings::kind;
use crate::world::{RobotId, World, WorldError};

/// Field half-length and half-width (§5.1): beam clamps x to the own half and y to the field.
const HALF_LENGTH: f64 = 15.0;
const HALF_WIDTH: f64 = 10.0;
/// Robots in one row of spawn spots.
const SPAWN_ROW: usize = 20;

/// Where a new robot stands before `init`: SimSpark builds it at (0, -1) (falling from
/// 1.5 m, §10.2 item 10); here it stands on the ground there, and later robots stand in a
/// row beside it, 0.8 m apart, so robots that have not been placed yet never overlap.
pub fn spawn_spot(slot: usize) -> (f64, f64) {
    let (row, col) = (slot / SPAWN_ROW, slot % SPAWN_ROW);
    (0.8 * col as f64, -1.0 - row as f64)
}

/// Beam (§3.4) in world coordinates: clamp to the own half, mirror for the right team, and
/// turn the team-frame heading (0 = towards the opponent goal) into the world yaw of the
/// robot's forward axis (0 = world +y). No beam noise: placements are exact and reproducible.
pub fn beam_to_world(side: Option<Side>, x: f64, y: f64, rot: f64) -> (f64, f64, f64) {
    let x = x.clamp(-HALF_LENGTH, 0.0);
    let y = y.clamp(-HALF_WIDTH, HALF_WIDTH);
    match side {
        Some(Side::Right) => (-x, -y, rot + 90.0),
        _ => (x, y, rot - 90.0),
    }
}

/// A joint command as SimSpark's joint effectors take it: a hinge joint reads the first
/// number as its velocity, a universal joint the first two (one is not enough for it), and
/// the rest is ignored with a warning.
fn drive_joint(world: &mut World, robot: RobotId, a: &Agent, name: &str, values: &[f64]) {
    let Some(&first) = values.first() else {
        return;
    };
    let taken = match world.set_hinge_velocity(robot, name, simspark_speed(first)) {
        Err(WorldError::WrongJointKind { .. }) if values.len() >= 2 => {
            let both = [simspark_speed(values[0]), simspark_speed(values[1])];
            world.set_universal_velocity(robot, name, both).map(|()| 2)
        }
        other => other.map(|()| 1),
    };
    match taken {
        Ok(n) if n < values.len() => a.warn(
            kind::LENIENT,
            format_args!(
                "({name} ...): {} numbers for a joint that takes {n}: the first {n} taken as \
                 its velocity, the rest ignored, as SimSpark does",
                values.len()
            ),
        ),
        Ok(_) => {}
        Err(e) => a.warn(kind::JOINT, format_args!("({name} ...) ignored: {e}")),
    }
}

/// The velocity SimSpark's clamp writes for a number: NaN is the lowest (it fails the
/// `v > 0` test and loses the `max(v, -max)`), infinities the extremes; finite for the world,
/// which clamps it to the joint's top speed.
fn simspark_speed(v: f64) -> f64 {
    if v.is_nan() {
        f64::MIN
    } else {
        v.clamp(f64::MIN, f64::MAX)
    }
}

impl Sim {
    /// Phase 3 (see the module doc of `sim`).
    pub(super) fn apply(&mut self) {
        let closed: Vec<_> = self
            .agents
            .iter()
            .filter(|(_, a)| a.closed)
            .map(|(id, _)| *id)
            .collect();
        for id in closed {
            let Some(a) = self.agents.remove(&id) else {
                continue;
            };
            debug!("agent {} ({}) removed", a.id, a.peer);
            if let Some(robot) = a.robot {
                self.world.remove_robot(robot);
            }
            if let Some(slot) = a.spawn_slot {
                self.spawn_slots.remove(&slot);
            }
            if let Some((side, unum)) = a.registration {
                self.teams.release(side, unum);
            }
        }

        for (monitor, command) in std::mem::take(&mut self.trainer_queue) {
            self.trainer(monitor, command);
        }

        let beam_allowed = self.game.beam_allowed();
        let Sim {
            world,
            agents,
            teams,
            spawn_slots,
            models,
            ..
        } = self;
        for a in agents.values_mut() {
            if let Some(model) = a.scene.take() {
                let slot = (0..).find(|s| !spawn_slots.contains(s)).unwrap_or(0);
                let (x, y) = spawn_spot(slot);
                match world.spawn_robot(&model, x, y, 0.0) {
                    Ok(robot) => {
                        spawn_slots.insert(slot);
                        a.spawn_slot = Some(slot);
                        a.robot = Some(robot);
                        a.visual = models.visual(&model);
                    }
                    Err(e) => {
                        a.warn(kind::BUILD, format_args!("robot could not be built: {e}"));
                        a.actions.clear();
                    }
                }
            }
            let Some(robot) = a.robot else {
                continue;
            };
            for command in std::mem::take(&mut a.actions) {
                match command {
                    Command::Init { unum, team } => {
                        match teams.register(team.as_deref(), unum, a.robot_type, a.registration) {
                            Ok(reg) => {
                                if a.registration.is_none() {
                                    a.announce = true;
                                }
                                a.registration = Some((reg.side, reg.unum));
                                let (x, y, yaw) = reg.place;
                                world.place_standing(robot, x, y, yaw);
                            }
                            Err(e) => a.refuse(kind::INIT, "init", format_args!("{e}")),
                        }
                    }
                    Command::Beam { .. } if !beam_allowed => {
                        debug!("agent {}: beam outside BeforeKickOff/Goal ignored", a.id);
                    }
                    Command::Beam { x, y, rot } => {
                        if x.is_finite() && y.is_finite() && rot.is_finite() {
                            let (x, y, yaw) =
                                beam_to_world(a.registration.map(|(s, _)| s), x, y, rot);
                            world.place_standing(robot, x, y, yaw);
                        } else {
                            a.warn(
                                kind::BEAM,
                                format_args!("beam with a non-finite value ignored (as SimSpark)"),
                            );
                        }
                    }
                    Command::Hinge { name, velocity } => {
                        drive_joint(world, robot, a, &name, &[velocity]);
                    }
                    Command::Universal { name, velocities } => {
                        drive_joint(world, robot, a, &name, &velocities);
                    }
                    Command::Joint { name, values } => {
                        drive_joint(world, robot, a, &name, &values);
                    }
                    other => warn!("agent {}: unexpected queued command {other}", a.id),
                }
            }
        }
        self.broadcast_says();
        self.pass_requests();
    }

    /// The registered players with robots, in client order.
    pub(super) fn players(&self) -> Vec<Player> {
        self.agents
            .values()
            .filter(|a| !a.closed)
            .filter_map(|a| {
                let (side, unum) = a.registration?;
                Some(Player {
                    robot: a.robot?,
                    side,
                    unum,
                })
            })
            .collect()
    }

    /// Hands this cycle's `(pass)` requests to the referee (refusals are logged).
    fn pass_requests(&mut self) {
        let players = self.players();
        for a in self.agents.values_mut() {
            if !std::mem::take(&mut a.pass) {
                continue;
            }
            let Some(me) = a.robot.and_then(|r| players.iter().find(|p| p.robot == r)) else {
                a.warn(kind::PASS, format_args!("pass without a team ignored"));
                continue;
            };
            if let Err(e) = self.game.request_pass(&self.world, &players, me) {
                debug!("agent {}: pass refused: {e}", a.id);
            }
        }
    }

    /// After the step: the referee's cycle.
    pub(super) fn referee(&mut self) {
        let players = self.players();
        self.game.update(&mut self.world, &players, CYCLE);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn beam_frames() {
        assert_eq!(
            beam_to_world(Some(Side::Left), -5.0, 1.0, 0.0),
            (-5.0, 1.0, -90.0)
        );
        assert_eq!(
            beam_to_world(Some(Side::Right), -5.0, 1.0, 0.0),
            (5.0, -1.0, 90.0)
        );
        assert_eq!(beam_to_world(None, 3.0, 20.0, 10.0), (0.0, 10.0, -80.0));
        assert_eq!(spawn_spot(0), (0.0, -1.0));
        assert_eq!(spawn_spot(21), (0.8, -2.0));
    }
}
