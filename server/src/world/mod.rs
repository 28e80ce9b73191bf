//! The physics world: a ground plane, gravity and robots, on rapier3d. No I/O.
//!
//! The simulation side (`sim`, `net`) owns one [`World`] in its loop thread and talks to it only
//! through the API below (the contract is `server/DESIGN.md`).
//!
//! # How a robot is simulated
//!
//! * **Reduced coordinates**: every joint is a rapier multibody joint, built generically from the
//!   spark-rsg model ([`build`]). Impulse joints cannot hold the Nao's chain of light links (see
//!   `shared/spec/PHYSICS-NOTES.md`); reduced coordinates can, which is also closer to ODE's
//!   direct `dWorldStep` solver that SimSpark uses. By default ([`Articulation::Limbs`]) the
//!   torso with the head and each leg and arm are five multibodies, each limb welded to the
//!   torso by one fixed impulse joint at its first hinge: rapier's articulated step costs about
//!   links × DoFs² per multibody, so this is 1.6 times fewer instructions per step than one
//!   28-DoF multibody ([`Articulation::Whole`]), and it stands as still.
//! * **Motors** ([`motor`]): SimSpark's hinge motor (target velocity, at most FMax) is expressed as
//!   implicit per-DoF damping plus a feed-forward torque, which the articulated dynamics solve
//!   exactly in one step.
//! * **Contacts** ([`contact`]): ODE's soft contacts mapped onto rapier's spring-like softness.
//! * **Perceptors** ([`sense`]) in the model's scene (pre-)order, as SimSpark emits them.
//! * **Placement** ([`place`]): upright, lowest point on the ground, no free fall.
//!
//! Everything is deterministic: rapier is built with `enhanced-determinism`, robots live in a
//! `BTreeMap` keyed by id, and every other collection is a `Vec` walked in a fixed order.

mod ball;
mod build;
mod contact;
mod convert;
mod field;
mod limbs;
mod motor;
mod place;
mod robot;
mod selfcol;
mod sense;

use std::collections::BTreeMap;

use nalgebra::{Isometry3, Vector3};
use rapier3d::prelude::*;
use spark_protocol::agent::Percept;

pub use contact::ContactConfig;
pub use field::{BALL_MASS, BALL_RADIUS};
use robot::Robot;

/// Gravity along world z, m/s² (SimSpark §4.5).
pub const GRAVITY_Z: f64 = -9.81;

/// World settings. [`Default`] is what the server uses.
#[derive(Debug, Clone, PartialEq)]
pub struct WorldConfig {
    /// Physics steps per cycle. Each is a full rapier step of `dt / substeps`.
    ///
    /// Default 1: SimSpark itself takes one ODE `dWorldStep` of 0.02 s per cycle, and one
    /// multibody step at 0.02 s holds every Nao type standing (tilt well under 1°) because the
    /// articulated dynamics and the implicit servo damping are solved directly, as ODE's direct
    /// solver does; contacts and joint stops are what the iterative part solves (see
    /// [`WorldConfig::solver_iterations`]). More substeps cost linearly (the articulated
    /// dynamics dominate) and are there for experiments.
    pub substeps: usize,
    /// Simulated time per cycle, s (SimSpark: 0.02).
    pub dt: f64,
    /// rapier solver iterations per step (its internal TGS sub-iterations for contacts and joint
    /// limits). Default 1: each iteration costs about as much as the articulated dynamics, and
    /// one already holds every type standing (10 s: torso height within 1.1 mm, tilt < 0.5°);
    /// 4 (rapier's default) gives 0.02 mm / 0.1° at a quarter of the speed
    /// (measured: 1 Nao idle ~6,200 vs ~1,440 steps/s under load).
    pub solver_iterations: usize,
    /// Servo gain D, N·m·s/rad: the damping each joint DoF gets towards its commanded velocity
    /// while the torque `D·|v_cmd − q̇|` stays below the joint's max force.
    pub servo_damping: f64,
    /// Contact parameters.
    pub contact: ContactConfig,
    /// SimSpark 0.7.3's hinge "range guard" (§3.2, quirk 30): a velocity command given while
    /// the joint sits at or beyond a stop is ignored and the previous velocity stays active.
    /// On by default because agents are tuned to it.
    pub range_guard: bool,
    /// Report ACC one step late, as SimSpark does (it samples the accelerometer before the
    /// step, quirk 15). Off by default: ACC describes the last step, like GYR and HJ.
    pub acc_lag: bool,
    /// How a robot is split into multibodies.
    pub articulation: Articulation,
    /// rapier's PGS iterations inside each solver iteration (`num_internal_pgs_iterations`).
    /// They iterate the constraints only (no new articulated dynamics), so they are cheap (5 %
    /// of a step from 8 to 12); the welds of [`Articulation::Limbs`] need them. Default 12: a
    /// standing robot's GYR stays within 0.1 °/s of rest and its ACC within 0.02 m/s² (8: 0.5
    /// °/s and 0.06 m/s²; 4: ACC still trembles by 0.05 m/s² after 1 s; 1: the robot sags by
    /// 9 mm and tilts 4°).
    pub pgs_iterations: usize,
}

/// How a robot's joints are grouped into rapier multibodies (`limbs` or `whole` in flags and
/// the config file).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Articulation {
    /// Torso with head, and each limb that carries at least three DoFs (the Nao's legs and
    /// arms), as multibodies of their own, the limbs welded to the torso.
    #[default]
    Limbs,
    /// One multibody per robot (the project's first model: 1.6 times the cost).
    Whole,
}

impl std::str::FromStr for Articulation {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "limbs" => Ok(Articulation::Limbs),
            "whole" => Ok(Articulation::Whole),
            _ => Err(format!("expected limbs or whole, got {s:?}")),
        }
    }
}

impl Default for WorldConfig {
    fn default() -> Self {
        WorldConfig {
            substeps: 1,
            dt: 0.02,
            solver_iterations: 1,
            servo_damping: 1.0e4,
            contact: ContactConfig::default(),
            range_guard: true,
            acc_lag: false,
            articulation: Articulation::Limbs,
            pgs_iterations: 12,
        }
    }
}

/// A robot in the world. Ids are never reused within one [`World`].
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug, PartialOrd, Ord)]
pub struct RobotId(pub u32);

/// What the world rejects. Every public call is total: bad input is an error or, for calls
/// without a result, a logged no-op.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum WorldError {
    /// No robot with this id (never spawned, or removed).
    #[error("no robot {0:?}")]
    UnknownRobot(RobotId),
    /// The robot has no effector of this name.
    #[error("robot has no effector `{0}`")]
    UnknownEffector(String),
    /// The robot has no joint with this perceptor or effector name.
    #[error("robot has no joint `{0}`")]
    UnknownJoint(String),
    /// A hinge command sent to a universal joint or the other way round.
    #[error("effector `{effector}` belongs to a {kind} joint")]
    WrongJointKind {
        /// The effector name.
        effector: String,
        /// The joint's actual kind.
        kind: &'static str,
    },
    /// A NaN or infinite number.
    #[error("{what} is not a finite number")]
    NonFinite {
        /// Which input.
        what: String,
    },
    /// The model cannot be built as one articulated robot.
    #[error("invalid robot model: {0}")]
    InvalidModel(String),
}

/// A robot's own percepts after the last step.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RobotSense {
    /// GYR, ACC, HJ/UJ and FRP (only while in contact) in SimSpark's pre-order (§2.1).
    pub percepts: Vec<Percept>,
    /// Index in `percepts` where the vision percept (`See`) belongs (after the head's joints);
    /// `percepts.len()` if the model has no vision perceptor.
    pub vision_slot: usize,
    /// The torso's world pose.
    pub torso: Isometry3<f64>,
}

/// The physics world: ground plane at z = 0, gravity −9.81 along z, the soccer field's goals,
/// walls and ball ([`field`]), robots.
pub struct World {
    config: WorldConfig,
    phys: PhysicsWorld,
    field: field::Field,
    robots: BTreeMap<RobotId, Robot>,
    next_id: u32,
    /// Robots that touched the ball during the last step, in id order.
    ball_touchers: Vec<RobotId>,
    /// Pairs of robots in contact after the last step (lower id first), in order.
    robot_contacts: Vec<(RobotId, RobotId)>,
}

impl World {
    /// An empty world with a ground plane. Out-of-range settings are clamped (at least one
    /// substep and one solver iteration, a positive finite `dt`).
    pub fn new(config: WorldConfig) -> World {
        let mut config = config;
        config.substeps = config.substeps.max(1);
        config.solver_iterations = config.solver_iterations.max(1);
        config.pgs_iterations = config.pgs_iterations.max(1);
        if !(config.dt.is_finite() && config.dt > 0.0) {
            tracing::warn!(dt = config.dt, "invalid world dt, using 0.02 s");
            config.dt = 0.02;
        }
        let mut phys = PhysicsWorld::new();
        phys.gravity = Vector::new(0.0, 0.0, GRAVITY_Z as f32);
        let p = &mut phys.integration_parameters;
        p.dt = (config.dt / config.substeps as f64) as f32;
        p.num_solver_iterations = config.solver_iterations;
        p.num_internal_pgs_iterations = config.pgs_iterations;
        config.contact.apply(p);
        contact::add_ground(&mut phys, &config.contact);
        let field = field::add_field(&mut phys, &config.contact);
        World {
            config,
            phys,
            field,
            robots: BTreeMap::new(),
            next_id: 0,
            ball_touchers: Vec::new(),
            robot_contacts: Vec::new(),
        }
    }

    /// The settings in force.
    pub fn config(&self) -> &WorldConfig {
        &self.config
    }

    /// Builds one robot (rapier multibodies rooted at the torso, [`Articulation`]) from a spark-rsg model, standing
    /// upright with its soles on the ground at (x, y) facing yaw (degrees, world frame, 0 = the
    /// robot's forward axis, local +y, along world +y), joints at 0, velocities 0.
    pub fn spawn_robot(
        &mut self,
        model: &spark_rsg::PhysicsView,
        x: f64,
        y: f64,
        yaw_deg: f64,
    ) -> Result<RobotId, WorldError> {
        finite("spawn position", &[x, y, yaw_deg])?;
        let group = self.free_group();
        let robot = build::build_robot(
            &mut self.phys,
            model,
            group,
            self.config.contact.friction,
            self.config.articulation == Articulation::Limbs,
        )?;
        let id = RobotId(self.next_id);
        self.next_id = self.next_id.wrapping_add(1);
        for &h in &robot.colliders {
            if let Some(c) = self.phys.colliders.get_mut(h) {
                c.user_data = u128::from(id.0) + 1;
            }
        }
        self.robots.insert(id, robot);
        self.place_standing(id, x, y, yaw_deg);
        tracing::debug!(?id, group, "robot spawned");
        Ok(id)
    }

    /// Removes a robot and everything it is made of. Unknown ids are ignored.
    pub fn remove_robot(&mut self, id: RobotId) {
        if let Some(robot) = self.robots.remove(&id) {
            robot.remove_from(&mut self.phys);
        }
    }

    /// Beam/init placement: upright, soles on the ground for the current joint angles (lowest point of
    /// the robot at z = 0, no penetration), torso yaw `yaw_deg`, all velocities zero.
    /// Unknown ids and non-finite numbers are logged and ignored.
    pub fn place_standing(&mut self, id: RobotId, x: f64, y: f64, yaw_deg: f64) {
        if finite("place_standing", &[x, y, yaw_deg]).is_err() {
            tracing::warn!(
                ?id,
                x,
                y,
                yaw_deg,
                "place_standing with non-finite numbers ignored"
            );
            return;
        }
        if let Some(robot) = self.robots.get_mut(&id) {
            place::place_standing(&mut self.phys, robot, x, y, yaw_deg);
        }
    }

    /// Trainer `(agent ... (pos X Y Z))`: translate so the torso centre is at `pos`, keep orientation, zero velocities.
    pub fn translate_torso(&mut self, id: RobotId, pos: [f64; 3]) {
        if finite("translate_torso", &pos).is_err() {
            tracing::warn!(?id, ?pos, "translate_torso with non-finite numbers ignored");
            return;
        }
        if let Some(robot) = self.robots.get_mut(&id) {
            let mut pose = robot.torso_pose(&self.phys);
            pose.translation.vector = Vector3::from(pos);
            place::set_root_pose(&mut self.phys, robot, pose);
        }
    }

    /// Trainer `(agent ... (move X Y Z ROT))`: torso to `pos`, upright, yaw `rot_deg`, zero velocities.
    pub fn move_torso(&mut self, id: RobotId, pos: [f64; 3], rot_deg: f64) {
        if finite("move_torso", &[pos[0], pos[1], pos[2], rot_deg]).is_err() {
            tracing::warn!(
                ?id,
                ?pos,
                rot_deg,
                "move_torso with non-finite numbers ignored"
            );
            return;
        }
        if let Some(robot) = self.robots.get_mut(&id) {
            let pose = place::upright(robot, Vector3::from(pos), rot_deg);
            place::set_root_pose(&mut self.phys, robot, pose);
        }
    }

    /// A hinge effector command (`he1` ...): target velocity in rad/s, clamped to the joint's max speed.
    pub fn set_hinge_velocity(
        &mut self,
        id: RobotId,
        effector: &str,
        rad_s: f64,
    ) -> Result<(), WorldError> {
        finite(effector, &[rad_s])?;
        let guard = self.config.range_guard;
        let robot = self
            .robots
            .get_mut(&id)
            .ok_or(WorldError::UnknownRobot(id))?;
        motor::command_hinge(&self.phys, robot, effector, rad_s, guard)
    }

    /// A universal joint effector command (rad/s about axis 1 and axis 2).
    pub fn set_universal_velocity(
        &mut self,
        id: RobotId,
        effector: &str,
        rad_s: [f64; 2],
    ) -> Result<(), WorldError> {
        finite(effector, &rad_s)?;
        let guard = self.config.range_guard;
        let robot = self
            .robots
            .get_mut(&id)
            .ok_or(WorldError::UnknownRobot(id))?;
        motor::command_universal(&self.phys, robot, effector, rad_s, guard)
    }

    /// Training extension: set joint angles (by perceptor or effector name, radians) with zero joint
    /// velocities, keeping the torso pose; then re-seat the robot on the ground if `standing`.
    ///
    /// Angles are clamped to the joint's stops. A universal joint takes `NAME` (axis 1) and
    /// `NAME:2` (axis 2). Nothing changes if any name is unknown or any angle is not finite.
    pub fn set_joint_angles(
        &mut self,
        id: RobotId,
        angles: &[(&str, f64)],
        standing: bool,
    ) -> Result<(), WorldError> {
        let robot = self
            .robots
            .get_mut(&id)
            .ok_or(WorldError::UnknownRobot(id))?;
        place::set_joint_angles(&mut self.phys, robot, angles, standing, None)
    }

    /// As [`World::set_joint_angles`], and also turns the torso to the world orientation
    /// `torso` (when given) before re-seating: the training extension's full pose, so a pose
    /// whose feet are flat only under a tilted torso stands flat.
    pub fn set_pose(
        &mut self,
        id: RobotId,
        angles: &[(&str, f64)],
        standing: bool,
        torso: Option<nalgebra::UnitQuaternion<f64>>,
    ) -> Result<(), WorldError> {
        let robot = self
            .robots
            .get_mut(&id)
            .ok_or(WorldError::UnknownRobot(id))?;
        place::set_joint_angles(&mut self.phys, robot, angles, standing, torso)
    }

    /// One cycle: `dt` (0.02 s) of simulated time, in [`WorldConfig::substeps`] rapier steps.
    pub fn step(&mut self) {
        let sub_dt = self.config.dt / self.config.substeps as f64;
        self.ball_touchers.clear();
        for robot in self.robots.values_mut() {
            robot.begin_cycle();
        }
        for _ in 0..self.config.substeps {
            let ball = self.field.before_step(&self.phys);
            for robot in self.robots.values_mut() {
                motor::apply(&mut self.phys, robot, self.config.servo_damping, sub_dt);
            }
            self.phys.step();
            self.field.roll(&mut self.phys, ball, sub_dt);
            for robot in self.robots.values_mut() {
                contact::accumulate_frp(&self.phys, robot, sub_dt);
            }
            self.collect_ball_touches();
        }
        self.collect_robot_contacts();
        for robot in self.robots.values_mut() {
            robot.end_cycle(
                &self.phys,
                self.config.dt,
                self.config.substeps,
                self.config.acc_lag,
            );
        }
    }

    /// The robot's own percepts after the last step, in SimSpark's pre-order (GYR, ACC, HJ/UJ,
    /// FRP only while in contact), plus the index where `See` belongs (after the head's joints).
    /// An unknown id gives an empty [`RobotSense`].
    pub fn sense(&self, id: RobotId) -> RobotSense {
        match self.robots.get(&id) {
            Some(robot) => sense::sense(&self.phys, robot),
            None => RobotSense {
                torso: Isometry3::identity(),
                ..RobotSense::default()
            },
        }
    }

    /// The torso's world pose (identity for an unknown id).
    pub fn torso_pose(&self, id: RobotId) -> Isometry3<f64> {
        self.robots
            .get(&id)
            .map(|r| r.torso_pose(&self.phys))
            .unwrap_or_else(Isometry3::identity)
    }

    /// The world pose of one of the robot's bodies by part name (`body`, `head`, `rthigh`, ...).
    pub fn body_pose(&self, id: RobotId, part: &str) -> Option<Isometry3<f64>> {
        self.robots.get(&id)?.body_pose(&self.phys, part)
    }

    /// Part names of the robot's bodies, in model order.
    pub fn robot_body_names(&self, id: RobotId) -> Vec<String> {
        self.robots
            .get(&id)
            .map(|r| r.body_names())
            .unwrap_or_default()
    }

    /// The robots, in id order.
    pub fn robots(&self) -> impl Iterator<Item = RobotId> + '_ {
        self.robots.keys().copied()
    }

    /// The lowest point of the robot's colliders (world z), for placement checks.
    pub fn lowest_point(&self, id: RobotId) -> Option<f64> {
        self.robots.get(&id).map(|r| r.lowest_point(&self.phys))
    }

    /// A collision-group bit for a new robot: the lowest one no living robot uses. Bit 0 is the
    /// ground and the field, bit 31 the ball. Beyond 30 robots bits are shared, and robots sharing a bit do not collide with
    /// each other (logged once per spawn).
    fn free_group(&self) -> u32 {
        let used: u32 = self.robots.values().fold(0, |m, r| m | (1 << r.group_bit));
        match (1..field::BALL_BIT).find(|b| used & (1 << b) == 0) {
            Some(b) => b,
            None => {
                let b = 1 + (self.next_id % (field::BALL_BIT - 1));
                tracing::warn!(
                    bit = b,
                    "more than 30 robots: sharing a collision group bit"
                );
                b
            }
        }
    }
}

/// `Err(NonFinite)` unless every number is finite.
fn finite(what: &str, values: &[f64]) -> Result<(), WorldError> {
    if values.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(WorldError::NonFinite {
            what: what.to_string(),
        })
    }
}
