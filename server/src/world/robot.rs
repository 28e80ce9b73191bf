//! A built robot: its parts (links, DoFs, joints, perceptors), read-only queries on them
//! (poses, joint state) and its removal. [`super::build`] makes one from a model.

use nalgebra::{Isometry3, UnitQuaternion, Vector3};
use rapier3d::prelude::*;
use smol_str::SmolStr;

use super::convert::pose_from_r;
use super::limbs::Tree;

/// One rigid body of a robot (a multibody link).
pub(crate) struct Link {
    /// Part name (`body`, `rthigh`, ...); virtual links get `NAME#ujoint` (a universal joint's
    /// middle) or `NAME#root` (a limb's welded root, [`super::limbs`]).
    pub(crate) name: String,
    /// The rapier body.
    pub(crate) handle: RigidBodyHandle,
    /// SimSpark drag: force = −linear·v, torque = −angular·ω.
    pub(crate) drag: (f64, f64),
}

/// One motorised revolute degree of freedom.
pub(crate) struct Dof {
    /// The moving link.
    pub(crate) child: RigidBodyHandle,
    /// Its parent link.
    pub(crate) parent: RigidBodyHandle,
    /// The hinge axis in the parent body's frame (unit).
    pub(crate) axis_parent: Vector3<f64>,
    /// Low stop, rad (−∞ without).
    pub(crate) lo: f64,
    /// High stop, rad (+∞ without).
    pub(crate) hi: f64,
    /// Max motor speed, rad/s (+∞ without).
    pub(crate) max_speed: f64,
    /// Max motor torque, N·m (ODE's default 0 without: the joint is limp).
    pub(crate) fmax: f64,
    /// Commanded velocity, rad/s (already clamped).
    pub(crate) v_cmd: f64,
    /// Frozen by the self-collision rule: held at zero velocity, commands ignored.
    pub(crate) frozen: bool,
}

/// Joint kinds the world simulates.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Kind {
    /// One DoF.
    Hinge,
    /// Two DoFs: `dofs[0]` is axis 1, `dofs[1]` axis 2.
    Universal,
    /// No DoF.
    Fixed,
}

impl Kind {
    pub(crate) fn name(self) -> &'static str {
        match self {
            Kind::Hinge => "hinge",
            Kind::Universal => "universal",
            Kind::Fixed => "fixed",
        }
    }
}

/// A model joint.
pub(crate) struct JointInfo {
    pub(crate) kind: Kind,
    pub(crate) perceptor: Option<SmolStr>,
    pub(crate) effector: Option<String>,
    /// `effector` packed by [`super::motor::name_key`] (0: none or too long), so the lookup
    /// of every joint command every cycle compares one integer per joint instead of a string.
    pub(crate) effector_key: u64,
    pub(crate) dofs: Vec<usize>,
}

/// One perceptor of the robot, in scene order.
pub(crate) enum SenseItem {
    Gyro { name: SmolStr, link: usize },
    Acc { name: SmolStr, link: usize },
    Joint(usize),
    Frp(usize),
    Vision,
}

/// A force resistance perceptor and what it measured in the current cycle.
pub(crate) struct Frp {
    pub(crate) name: SmolStr,
    pub(crate) link: usize,
    pub(crate) colliders: Vec<ColliderHandle>,
    /// Σ force (world) over the cycle's substeps.
    pub(crate) f_sum: Vector3<f64>,
    /// Σ normal-force-weighted contact points (world).
    pub(crate) p_sum: Vector3<f64>,
    /// Σ normal force magnitudes.
    pub(crate) w_sum: f64,
    /// Last reported contact point and force (foot frame).
    pub(crate) point: [f64; 3],
    pub(crate) force: [f64; 3],
    /// Whether the last cycle had contact.
    pub(crate) present: bool,
}

/// A robot in the world.
pub(crate) struct Robot {
    pub(crate) group_bit: u32,
    /// Index in `links` of the root (torso).
    pub(crate) root: usize,
    pub(crate) links: Vec<Link>,
    pub(crate) colliders: Vec<ColliderHandle>,
    pub(crate) dofs: Vec<Dof>,
    pub(crate) joints: Vec<JointInfo>,
    pub(crate) items: Vec<SenseItem>,
    pub(crate) frps: Vec<Frp>,
    /// Box colliders for the self-collision rule.
    pub(crate) sc_boxes: Vec<super::selfcol::ScBox>,
    /// The torso's orientation in the model (its "upright").
    pub(crate) root_rot0: UnitQuaternion<f64>,
    /// The link whose acceleration ACC reports (the accelerometer's body).
    pub(crate) acc_link: usize,
    /// Its COM velocity at the end of the previous cycle (world).
    pub(crate) prev_linvel: Vector3<f64>,
    /// Accelerometer value of the last cycle and of the one before (torso frame).
    pub(crate) acc: [f64; 3],
    pub(crate) acc_prev: [f64; 3],
    /// The robot's multibodies, the torso's first, then the limbs' in tree order (a parent's
    /// before its children's).
    pub(crate) trees: Vec<Tree>,
    /// Per-DoF (multibody, assembly id, damping) of the current substep; reused by the motor
    /// update.
    pub(crate) damping_scratch: Vec<(MultibodyIndex, usize, f64)>,
}

impl Robot {
    /// The torso's world pose.
    pub(crate) fn torso_pose(&self, phys: &PhysicsWorld) -> Isometry3<f64> {
        pose_from_r(phys.bodies[self.links[self.root].handle].position())
    }

    /// A body's world pose by part name.
    pub(crate) fn body_pose(&self, phys: &PhysicsWorld, part: &str) -> Option<Isometry3<f64>> {
        let l = self.links.iter().find(|l| l.name == part)?;
        Some(pose_from_r(phys.bodies[l.handle].position()))
    }

    /// Part names in model order (virtual links last).
    pub(crate) fn body_names(&self) -> Vec<String> {
        self.links.iter().map(|l| l.name.clone()).collect()
    }

    /// Lowest world z of any collider, from the bodies' current poses.
    pub(crate) fn lowest_point(&self, phys: &PhysicsWorld) -> f64 {
        let mut z = f64::INFINITY;
        for &h in &self.colliders {
            let Some(c) = phys.colliders.get(h) else {
                continue;
            };
            let (Some(parent), Some(local)) = (c.parent(), c.position_wrt_parent()) else {
                continue;
            };
            let pose = *phys.bodies[parent].position() * *local;
            z = z.min(c.shape().compute_aabb(&pose).mins.z as f64);
        }
        z
    }

    /// The multibody a DoF belongs to and its index among that multibody's DoFs.
    pub(crate) fn dof_slot(phys: &PhysicsWorld, dof: &Dof) -> Option<(MultibodyIndex, usize)> {
        let link = phys.multibody_joints.rigid_body_link(dof.child)?;
        let mb = phys.multibody_joints.get_multibody(link.multibody)?;
        Some((link.multibody, mb.link(link.id)?.assembly_id()))
    }

    /// Current angle and rate of a DoF (rad, rad/s).
    pub(crate) fn dof_state(phys: &PhysicsWorld, dof: &Dof) -> (f64, f64) {
        let Some(id) = phys.multibody_joints.rigid_body_link(dof.child) else {
            return (0.0, 0.0);
        };
        let Some(mb) = phys.multibody_joints.get_multibody(id.multibody) else {
            return (0.0, 0.0);
        };
        let Some(link) = mb.link(id.id) else {
            return (0.0, 0.0);
        };
        let q = link.joint().coords()[3] as f64;
        let qd = mb.joint_velocity(link).get(0).copied().unwrap_or(0.0) as f64;
        (q, qd)
    }

    /// Removes every body (with its colliders and joints).
    pub(crate) fn remove_from(self, phys: &mut PhysicsWorld) {
        for l in self.links.iter().rev() {
            phys.bodies.remove(
                l.handle,
                &mut phys.islands,
                &mut phys.colliders,
                &mut phys.impulse_joints,
                &mut phys.multibody_joints,
                &mut phys.soft_bodies,
                true,
            );
        }
    }
}
