//! The physics world: the field, the ball and robots, stepped as SimSpark steps them. No I/O.
//!
//! The simulation side (`sim`, `net`) owns one [`World`] in its loop thread and talks to it only
//! through the API below (the contract is `server/DESIGN.md`).
//!
//! # How the world is simulated
//!
//! * **ODE's step** ([`spark_physics`]): bodies in maximal coordinates, joints and contacts as
//!   constraint rows with ERP/CFM, motors as velocity rows bounded by FMax, the boxed LCP solved
//!   exactly, semi-implicit Euler, auto-disable: the equations SimSpark's `dWorldStep` solves,
//!   so that agents tuned on SimSpark walk, kick and fall here as there.
//! * **Collision** ([`spark_physics::collide`], [`contacts`]): ODE's kernels for everything against the field
//!   plane and the ball, parry's manifolds for robot against robot or goal post.
//! * **Robots** ([`build`]) from spark-rsg models, every number through `float` as SimSpark's
//!   scene graph passes it to ODE; **motors** ([`motor`]) as SimSpark's hinge effector writes
//!   them; **perceptors** ([`sense`]) as SimSpark's compute them; **placement** ([`place`]).
//!
//! Everything is deterministic: robots live in a `BTreeMap` keyed by id and every other
//! collection is a `Vec` walked in a fixed order.

mod ball;
mod build;
mod contacts;
mod field;
mod motor;
mod place;
mod robot;
mod selfcol;
mod sense;

use std::collections::BTreeMap;

use nalgebra::{Isometry3, Vector3};

pub use field::{BALL_MASS, BALL_RADIUS};
use robot::Robot;
pub use spark_physics::{SolveStats, StepStats};

/// Gravity along world z, m/s² (SimSpark §4.5).
pub const GRAVITY_Z: f64 = -9.81;

/// Where robots come into the world and where init and beam put them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Spawn {
    /// Built standing on its soles at the spawn spot; init and beam put the soles on the
    /// ground (no free fall, no drop).
    #[default]
    Standing,
    /// As SimSpark: built at the model's pose (the Nao's torso at (0, −1, 1.5), falling), init
    /// and beam put the torso at 0.4 m whatever the leg length (quirks 10-11).
    Simspark,
}

impl std::str::FromStr for Spawn {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "standing" => Ok(Spawn::Standing),
            "simspark" => Ok(Spawn::Simspark),
            _ => Err(format!("expected standing or simspark, got {s:?}")),
        }
    }
}

/// World settings. [`Default`] is what the server uses.
#[derive(Debug, Clone, PartialEq)]
pub struct WorldConfig {
    /// Physics steps per cycle, each of `dt / substeps` (SimSpark: 1).
    pub substeps: usize,
    /// Simulated time per cycle, s (SimSpark: 0.02; ODE gets it as a `float`, as SimSpark
    /// passes it).
    pub dt: f64,
    /// SimSpark 0.7.3's hinge "range guard" (§3.2, quirk 30): a velocity command given while
    /// the joint sits at or beyond a stop is ignored and the previous velocity stays active.
    pub range_guard: bool,
    /// Sample ACC before the step, as SimSpark does (quirk 15: it reports the step before);
    /// off, ACC describes the last step, like GYR and HJ.
    pub acc_lag: bool,
    /// Spawn and placement.
    pub spawn: Spawn,
    /// ODE's auto-disable (SimSpark turns it on): bodies still for 10 steps sleep until
    /// something wakes them.
    pub auto_disable: bool,
    /// Overrides every joint's max motor force, N·m (a deliberately wrong model for the
    /// fidelity checks).
    pub fmax_override: Option<f64>,
}

impl Default for WorldConfig {
    fn default() -> Self {
        WorldConfig {
            substeps: 1,
            dt: 0.02,
            range_guard: true,
            acc_lag: false,
            spawn: Spawn::Standing,
            auto_disable: true,
            fmax_override: None,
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
    pub percepts: Vec<spark_protocol::agent::Percept>,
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
    dynamics: spark_physics::Dynamics,
    field: field::Field,
    robots: BTreeMap<RobotId, Robot>,
    next_id: u32,
    pass: contacts::Pass,
    /// Robots that touched the ball during the last step, in id order.
    ball_touchers: Vec<RobotId>,
    /// Pairs of robots in contact after the last step (lower id first), in order.
    robot_contacts: Vec<(RobotId, RobotId)>,
}

impl World {
    /// An empty world with the field. Out-of-range settings are clamped (at least one substep,
    /// a positive finite `dt`).
    pub fn new(config: WorldConfig) -> World {
        let mut config = config;
        config.substeps = config.substeps.max(1);
        if !(config.dt.is_finite() && config.dt > 0.0) {
            tracing::warn!(dt = config.dt, "invalid world dt, using 0.02 s");
            config.dt = 0.02;
        }
        let defaults = spark_physics::Params::default();
        // SimSpark's world settings, each through `float` (spark.rb).
        let params = spark_physics::Params {
            gravity: Vector3::new(0.0, 0.0, build::f32r(GRAVITY_Z)),
            cfm: build::f32r(1e-5),
            contact: spark_physics::ContactParams {
                surface_layer: build::f32r(0.001),
                ..defaults.contact
            },
            auto_disable: defaults.auto_disable.filter(|_| config.auto_disable),
            ..defaults
        };
        let mut dynamics = spark_physics::Dynamics::new(params);
        let field = field::add_field(&mut dynamics);
        World {
            config,
            dynamics,
            field,
            robots: BTreeMap::new(),
            next_id: 0,
            pass: contacts::Pass::default(),
            ball_touchers: Vec::new(),
            robot_contacts: Vec::new(),
        }
    }

    /// The settings in force.
    pub fn config(&self) -> &WorldConfig {
        &self.config
    }

    /// What the last physics step did (islands, rows, solver rounds).
    pub fn step_stats(&self) -> StepStats {
        self.dynamics.stats()
    }

    /// Builds one robot from a spark-rsg model. With [`Spawn::Standing`] it stands upright
    /// with its soles on the ground at (x, y) facing yaw (degrees, world frame, 0 = the
    /// robot's forward axis, local +y, along world +y), joints at 0, velocities 0; with
    /// [`Spawn::Simspark`] it is left where the model builds it (in the air), as SimSpark does.
    pub fn spawn_robot(
        &mut self,
        model: &spark_rsg::PhysicsView,
        x: f64,
        y: f64,
        yaw_deg: f64,
    ) -> Result<RobotId, WorldError> {
        finite("spawn position", &[x, y, yaw_deg])?;
        let mut robot = build::build_robot(&mut self.dynamics, model, self.config.fmax_override)?;
        let id = RobotId(self.next_id);
        self.next_id = self.next_id.wrapping_add(1);
        robot.restart_acc(&self.dynamics);
        if self.config.spawn == Spawn::Standing {
            place::place(&mut self.dynamics, &mut robot, x, y, yaw_deg, true);
        } else {
            // SimSpark's accelerometer reads 0 until its first sample, which the build step
            // does not take.
            robot.acc.value = [0.0; 3];
            robot.acc.skip = self.config.acc_lag;
        }
        self.robots.insert(id, robot);
        tracing::debug!(?id, "robot spawned");
        Ok(id)
    }

    /// Removes a robot and everything it is made of. Unknown ids are ignored.
    pub fn remove_robot(&mut self, id: RobotId) {
        if let Some(robot) = self.robots.remove(&id) {
            robot.remove_from(&mut self.dynamics);
        }
    }

    /// Beam/init placement: upright with torso yaw `yaw_deg`, all velocities zero; soles on
    /// the ground ([`Spawn::Standing`]) or torso at 0.4 m ([`Spawn::Simspark`]). Unknown ids and
    /// non-finite numbers are logged and ignored.
    pub fn place_standing(&mut self, id: RobotId, x: f64, y: f64, yaw_deg: f64) {
        if finite("place_standing", &[x, y, yaw_deg]).is_err() {
            tracing::warn!(
                ?id,
                x,
                y,
                yaw_deg,
                "placement with non-finite numbers ignored"
            );
            return;
        }
        let standing = self.config.spawn == Spawn::Standing;
        if let Some(robot) = self.robots.get_mut(&id) {
            place::place(&mut self.dynamics, robot, x, y, yaw_deg, standing);
            self.after_teleport(id);
        }
    }

    /// Trainer `(agent ... (pos X Y Z))`: translate so the torso centre is at `pos`, keep orientation, zero velocities.
    pub fn translate_torso(&mut self, id: RobotId, pos: [f64; 3]) {
        if finite("translate_torso", &pos).is_err() {
            tracing::warn!(?id, ?pos, "translate_torso with non-finite numbers ignored");
            return;
        }
        let wake = self.config.spawn == Spawn::Standing;
        if let Some(robot) = self.robots.get_mut(&id) {
            let mut pose = robot.torso_pose(&self.dynamics);
            pose.translation.vector = Vector3::from(pos);
            place::set_root_pose(&mut self.dynamics, robot, pose, wake);
            self.after_teleport(id);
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
        let wake = self.config.spawn == Spawn::Standing;
        if let Some(robot) = self.robots.get_mut(&id) {
            let pose = place::upright(robot, Vector3::from(pos), rot_deg);
            place::set_root_pose(&mut self.dynamics, robot, pose, wake);
            self.after_teleport(id);
        }
    }

    /// After a teleport: with exact ACC timing the accelerometer's history restarts at rest
    /// (SimSpark's keeps its last sample, so its next reading shows the jump).
    fn after_teleport(&mut self, id: RobotId) {
        if !self.config.acc_lag
            && let Some(robot) = self.robots.get_mut(&id)
        {
            robot.restart_acc(&self.dynamics);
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
        motor::command_hinge(&mut self.dynamics, robot, effector, rad_s, guard)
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
        motor::command_universal(&mut self.dynamics, robot, effector, rad_s, guard)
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
        self.set_pose(id, angles, standing, None)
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
        place::set_joint_angles(&mut self.dynamics, robot, angles, standing, torso)?;
        robot.restart_acc(&self.dynamics);
        Ok(())
    }

    /// One cycle: `dt` (0.02 s) of simulated time, in [`WorldConfig::substeps`] steps, each as
    /// SimSpark's: pre-physics (drag, the accelerometer's sample with SimSpark timing), the
    /// collision pass, ODE's step, then the perceptors' readout.
    pub fn step(&mut self) {
        let h = build::f32r(self.config.dt / self.config.substeps as f64);
        self.ball_touchers.clear();
        self.robot_contacts.clear();
        for s in 0..self.config.substeps {
            for robot in self.robots.values_mut() {
                if s == 0 && self.config.acc_lag {
                    robot.sample_acc(&self.dynamics, self.config.dt);
                }
                robot.clear_touches();
                motor::apply_drag(&mut self.dynamics, robot);
            }
            self.field.apply_drag(&mut self.dynamics);
            self.pass.collect(&self.dynamics, &self.field, &self.robots);
            self.dynamics.step(h, &self.pass.contacts);
            self.record_contacts();
        }
        for robot in self.robots.values_mut() {
            robot.finish_frp(&self.dynamics);
            if !self.config.acc_lag {
                robot.sample_acc(&self.dynamics, self.config.dt);
            }
        }
        self.robot_contacts.sort();
        self.robot_contacts.dedup();
    }

    /// Feeds the step's contact forces to the force resistance perceptors and records ball
    /// touches and robot contacts.
    fn record_contacts(&mut self) {
        use contacts::Owner;
        for (i, (c, m)) in self.pass.contacts.iter().zip(&self.pass.meta).enumerate() {
            let f = self.dynamics.contact_force(i);
            for (owner, force) in [(m.first, f), (m.second, -f)] {
                if let Owner::Robot { id, collider } = owner
                    && let Some(robot) = self.robots.get_mut(&id)
                    && let Some(frp) = robot.colliders[collider].frp
                {
                    robot.frps[frp].touches.push((c.pos, force));
                }
            }
            match (m.first, m.second) {
                (Owner::Robot { id, .. }, Owner::Ball) | (Owner::Ball, Owner::Robot { id, .. }) => {
                    if let Err(at) = self.ball_touchers.binary_search(&id) {
                        self.ball_touchers.insert(at, id);
                    }
                }
                (Owner::Robot { id: a, .. }, Owner::Robot { id: b, .. }) if a != b => {
                    self.robot_contacts.push((a.min(b), a.max(b)));
                }
                _ => {}
            }
        }
    }

    /// The robot's own percepts after the last step, in SimSpark's pre-order (GYR, ACC, HJ/UJ,
    /// FRP only while in contact), plus the index where `See` belongs (after the head's joints).
    /// An unknown id gives an empty [`RobotSense`].
    pub fn sense(&self, id: RobotId) -> RobotSense {
        match self.robots.get(&id) {
            Some(robot) => sense::sense(&self.dynamics, robot),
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
            .map(|r| r.torso_pose(&self.dynamics))
            .unwrap_or_else(Isometry3::identity)
    }

    /// The world pose of one of the robot's bodies by part name (`body`, `head`, `rthigh`, ...).
    pub fn body_pose(&self, id: RobotId, part: &str) -> Option<Isometry3<f64>> {
        self.robots.get(&id)?.body_pose(&self.dynamics, part)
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
        self.robots.get(&id).map(|r| r.lowest_point(&self.dynamics))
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
