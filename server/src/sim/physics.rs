//! What the simulation loop needs from a world: the seam of `DESIGN.md` as a trait, so the
//! loop's timing and protocol logic can be tested against a cheap kinematic double
//! ([`super::kinematic::KinematicWorld`]) as well as run on the rapier world.

use nalgebra::Isometry3;
use spark_protocol::agent::Percept;
use spark_rsg::PhysicsView;

/// A robot's own percepts after the last step.
#[derive(Debug, Clone, PartialEq)]
pub struct Sense {
    /// GYR, ACC, HJ/UJ and FRP (only while in contact), in SimSpark's pre-order.
    pub percepts: Vec<Percept>,
    /// Where `See` belongs in `percepts` (after the head's joints).
    pub vision_slot: usize,
    /// The torso's pose in the world frame.
    pub torso: Isometry3<f64>,
}

/// The world operations the simulation uses (see `DESIGN.md` for the exact meaning of each).
///
/// Every call must be deterministic: the same calls in the same order give bit-identical
/// results. The loop guarantees a fixed order (agents by client id, commands in arrival order).
pub trait Physics {
    /// A robot's handle.
    type Robot: Copy + Eq + std::fmt::Debug;
    /// Why a call was refused (unknown effector, bad model).
    type Error: std::fmt::Display;

    /// Builds a robot standing at (x, y) facing `yaw_deg` (0 = world +y).
    fn spawn_robot(
        &mut self,
        model: &PhysicsView,
        x: f64,
        y: f64,
        yaw_deg: f64,
    ) -> Result<Self::Robot, Self::Error>;
    /// Removes a robot.
    fn remove_robot(&mut self, robot: Self::Robot);
    /// Init/beam placement: upright, soles on the ground, velocities zero.
    fn place_standing(&mut self, robot: Self::Robot, x: f64, y: f64, yaw_deg: f64);
    /// Trainer `pos`: torso centre to `pos`, orientation kept, velocities zero.
    fn translate_torso(&mut self, robot: Self::Robot, pos: [f64; 3]);
    /// Trainer `move`: torso centre to `pos`, upright, yaw `rot_deg`, velocities zero.
    fn move_torso(&mut self, robot: Self::Robot, pos: [f64; 3], rot_deg: f64);
    /// A hinge effector command, rad/s.
    fn set_hinge_velocity(
        &mut self,
        robot: Self::Robot,
        effector: &str,
        rad_s: f64,
    ) -> Result<(), Self::Error>;
    /// A universal joint effector command, rad/s per axis.
    fn set_universal_velocity(
        &mut self,
        robot: Self::Robot,
        effector: &str,
        rad_s: [f64; 2],
    ) -> Result<(), Self::Error>;
    /// Training extension: joint angles (radians, by perceptor or effector name) with zero
    /// joint velocities; re-seats the robot on the ground if `standing`.
    fn set_joint_angles(
        &mut self,
        robot: Self::Robot,
        angles: &[(&str, f64)],
        standing: bool,
    ) -> Result<(), Self::Error>;
    /// One cycle of 0.02 s.
    fn step(&mut self);
    /// The robot's percepts after the last step.
    fn sense(&self, robot: Self::Robot) -> Sense;
}
