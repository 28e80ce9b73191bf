//! A built robot: its parts (links, colliders, DoFs, joints, perceptors) and read-only queries
//! on them. [`super::build`] makes one from a model.

use nalgebra::{Isometry3, UnitQuaternion, Vector3};
use smol_str::SmolStr;

use spark_physics::collide::{Geom, Placed};
use spark_physics::{Dynamics, Surface};

/// One rigid body of a robot.
pub(crate) struct Link {
    /// Part name (`body`, `rthigh`, ...).
    pub(crate) name: String,
    /// The body in [`Dynamics`].
    pub(crate) body: usize,
    /// SimSpark drag: force = −linear·v, torque = −angular·ω.
    pub(crate) drag: (f64, f64),
}

/// One collider of a robot.
pub(crate) struct RobotCollider {
    /// Index into [`Robot::links`].
    pub(crate) link: usize,
    pub(crate) geom: Geom,
    /// Pose in the body's frame.
    pub(crate) local: Isometry3<f64>,
    pub(crate) surface: Surface,
    /// The force resistance perceptor fed by this collider's contacts.
    pub(crate) frp: Option<usize>,
    /// `setName`, `addNotCollideWithColliderName`, `addSCFreezeJointEffName` (self-collision
    /// rule, boxes only).
    pub(crate) name: Option<String>,
    pub(crate) not_collide_with: Vec<String>,
    pub(crate) freeze: Vec<String>,
}

/// One motorised rotational degree of freedom: axis `axis` (0 or 1) of dynamics joint
/// `joint`.
pub(crate) struct Dof {
    pub(crate) joint: usize,
    pub(crate) axis: usize,
    /// Stops, rad (±∞ without).
    pub(crate) lo: f64,
    pub(crate) hi: f64,
    /// Max motor speed, rad/s (+∞ without).
    pub(crate) max_speed: f64,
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
    /// `effector` packed by [`super::motor::name_key`] (0: none or too long).
    pub(crate) effector_key: u64,
    pub(crate) dofs: Vec<usize>,
    /// The parent link.
    pub(crate) parent: usize,
    /// Anchor and axes in the parent link's frame at build (for setting poses by angle).
    pub(crate) anchor: Vector3<f64>,
    pub(crate) axes: [Vector3<f64>; 2],
    /// The child's pose in the parent's frame at zero angles.
    pub(crate) rest: Isometry3<f64>,
}

/// One perceptor of the robot, in scene order.
pub(crate) enum SenseItem {
    Gyro { name: SmolStr, link: usize },
    Acc { name: SmolStr, link: usize },
    Joint(usize),
    Frp(usize),
    Vision,
}

/// A force resistance perceptor and what it measured (SimSpark's `ForceResistancePerceptor`).
pub(crate) struct Frp {
    pub(crate) name: SmolStr,
    pub(crate) link: usize,
    /// This step's contacts: (pre-step contact point, force on the foot), world frame.
    pub(crate) touches: Vec<(Vector3<f64>, Vector3<f64>)>,
    /// Last reported contact point and force (foot frame).
    pub(crate) point: [f64; 3],
    pub(crate) force: [f64; 3],
    /// Whether the last cycle had contact.
    pub(crate) present: bool,
}

/// The accelerometer's memory (SimSpark's `Accelerometer`: float velocity of the last sample).
pub(crate) struct Accel {
    pub(crate) link: usize,
    pub(crate) last_vel: Vector3<f32>,
    /// The value reported now, torso frame, m/s².
    pub(crate) value: [f64; 3],
    /// Skip the next sample: SimSpark builds a robot during a step's pre-physics, after its
    /// perceptors' turn, so the first perception still reads the initial 0.
    pub(crate) skip: bool,
}

/// A robot in the world.
pub(crate) struct Robot {
    /// Index in `links` of the root (torso).
    pub(crate) root: usize,
    pub(crate) links: Vec<Link>,
    pub(crate) colliders: Vec<RobotCollider>,
    pub(crate) dofs: Vec<Dof>,
    pub(crate) joints: Vec<JointInfo>,
    pub(crate) items: Vec<SenseItem>,
    pub(crate) frps: Vec<Frp>,
    pub(crate) acc: Accel,
    /// The torso's orientation in the model (its "upright").
    pub(crate) root_rot0: UnitQuaternion<f64>,
    /// Links in an order where each parent comes before its children, with the joint that
    /// connects it to its parent (`None` for the root).
    pub(crate) tree: Vec<(usize, Option<usize>)>,
}

impl Robot {
    /// The torso's world pose.
    pub(crate) fn torso_pose(&self, d: &Dynamics) -> Isometry3<f64> {
        d.body(self.links[self.root].body).pose()
    }

    /// A body's world pose by part name.
    pub(crate) fn body_pose(&self, d: &Dynamics, part: &str) -> Option<Isometry3<f64>> {
        let l = self.links.iter().find(|l| l.name == part)?;
        Some(d.body(l.body).pose())
    }

    /// Part names in model order.
    pub(crate) fn body_names(&self) -> Vec<String> {
        self.links.iter().map(|l| l.name.clone()).collect()
    }

    /// A collider at its current world pose.
    pub(crate) fn placed(&self, d: &Dynamics, c: &RobotCollider) -> Placed {
        let b = d.body(self.links[c.link].body);
        Placed {
            geom: c.geom,
            pos: b.pos + b.rot * c.local.translation.vector,
            rot: b.rot * c.local.rotation.to_rotation_matrix().into_inner(),
        }
    }

    /// Lowest world z of any collider, from the bodies' current poses.
    pub(crate) fn lowest_point(&self, d: &Dynamics) -> f64 {
        self.colliders
            .iter()
            .map(|c| self.placed(d, c).aabb().0.z)
            .fold(f64::INFINITY, f64::min)
    }

    /// The robot's bounding box (all colliders).
    pub(crate) fn aabb(&self, d: &Dynamics) -> (Vector3<f64>, Vector3<f64>) {
        let mut lo = Vector3::repeat(f64::INFINITY);
        let mut hi = Vector3::repeat(f64::NEG_INFINITY);
        for c in &self.colliders {
            let (a, b) = self.placed(d, c).aabb();
            lo = lo.inf(&a);
            hi = hi.sup(&b);
        }
        (lo, hi)
    }

    /// Removes every body (and with them their joints).
    pub(crate) fn remove_from(&self, d: &mut Dynamics) {
        for l in self.links.iter().rev() {
            d.remove_body(l.body);
        }
    }
}
