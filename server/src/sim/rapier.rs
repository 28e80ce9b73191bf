//! The rapier world behind the simulation's seam.

use spark_rsg::PhysicsView;

use super::physics::{Physics, Sense};
use crate::world::{RobotId, World, WorldConfig, WorldError};

/// The world the server runs, with the world module's default settings.
pub fn default_world() -> World {
    World::new(WorldConfig::default())
}

impl Physics for World {
    type Robot = RobotId;
    type Error = WorldError;

    fn spawn_robot(
        &mut self,
        model: &PhysicsView,
        x: f64,
        y: f64,
        yaw_deg: f64,
    ) -> Result<RobotId, WorldError> {
        World::spawn_robot(self, model, x, y, yaw_deg)
    }

    fn remove_robot(&mut self, robot: RobotId) {
        World::remove_robot(self, robot);
    }

    fn place_standing(&mut self, robot: RobotId, x: f64, y: f64, yaw_deg: f64) {
        World::place_standing(self, robot, x, y, yaw_deg);
    }

    fn translate_torso(&mut self, robot: RobotId, pos: [f64; 3]) {
        World::translate_torso(self, robot, pos);
    }

    fn move_torso(&mut self, robot: RobotId, pos: [f64; 3], rot_deg: f64) {
        World::move_torso(self, robot, pos, rot_deg);
    }

    fn set_hinge_velocity(
        &mut self,
        robot: RobotId,
        effector: &str,
        rad_s: f64,
    ) -> Result<(), WorldError> {
        World::set_hinge_velocity(self, robot, effector, rad_s)
    }

    fn set_universal_velocity(
        &mut self,
        robot: RobotId,
        effector: &str,
        rad_s: [f64; 2],
    ) -> Result<(), WorldError> {
        World::set_universal_velocity(self, robot, effector, rad_s)
    }

    fn set_joint_angles(
        &mut self,
        robot: RobotId,
        angles: &[(&str, f64)],
        standing: bool,
    ) -> Result<(), WorldError> {
        World::set_joint_angles(self, robot, angles, standing)
    }

    fn step(&mut self) {
        World::step(self);
    }

    fn sense(&self, robot: RobotId) -> Sense {
        let s = World::sense(self, robot);
        Sense {
            percepts: s.percepts,
            vision_slot: s.vision_slot,
            torso: s.torso,
        }
    }
}
