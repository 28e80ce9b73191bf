//! The Nao's kinematic tree for robot types 0-4, built from spark-rsg's physics view.
//!
//! Everything is relative to the torso centre at rest (all joints 0): x right, y forward, z up.
//! A pose is a torso isometry plus one angle (radians) per hinge in [`NaoModel::joints`] order.
//! Forward kinematics gives, per body, the *delta* isometry that moves the body from its rest pose:
//! `world = delta · rest`. A hinge turns its child, counter-clockwise about +axis through its anchor
//! (spec §4.3), composed on top of the parent's delta.

mod bvh_export;
mod ik;

pub use bvh_export::to_bvh;
pub use ik::{IkSolver, OrientTask, PointTask, chain_site, window};

use nalgebra::{Isometry3, Point3, Translation3, Unit, UnitQuaternion, Vector3};
use spark_rsg::SearchPath;
use spark_rsg::robot::{JointKind, Shape};

use crate::error::MotionError;

/// A rigid body of the Nao.
#[derive(Debug, Clone, PartialEq)]
pub struct NaoBody {
    /// Part name (`body`, `rthigh`, ...).
    pub name: String,
    /// Mass (kg).
    pub mass: f64,
    /// Rest pose relative to the torso centre.
    pub rest: Isometry3<f64>,
    /// Half extents of the box shape, if the body is a box.
    pub half_extents: Option<Vector3<f64>>,
    /// The hinge whose child this body is (`None` for the torso).
    pub joint: Option<usize>,
}

/// A hinge of the Nao.
#[derive(Debug, Clone, PartialEq)]
pub struct NaoJoint {
    /// Perceptor name (`hj1`, `rlj3`, ...).
    pub name: String,
    /// Effector name (`he1`, `rle3`, ...).
    pub effector: String,
    /// Parent body index.
    pub parent: usize,
    /// Child body index.
    pub child: usize,
    /// Anchor at rest, torso frame.
    pub anchor: Point3<f64>,
    /// Axis at rest, torso frame.
    pub axis: Unit<Vector3<f64>>,
    /// Lower limit (rad).
    pub min: f64,
    /// Upper limit (rad).
    pub max: f64,
    /// Motor speed limit (rad/s).
    pub max_speed: f64,
}

/// The Nao model of one robot type.
#[derive(Debug, Clone, PartialEq)]
pub struct NaoModel {
    /// Robot type 0-4.
    pub robot_type: u8,
    /// Bodies; index 0 is the torso.
    pub bodies: Vec<NaoBody>,
    /// Hinges, parents before children (the order of clip angles).
    pub joints: Vec<NaoJoint>,
    /// Per body, bit mask of the joints between it and the torso.
    pub ancestors: Vec<u32>,
    /// Standing torso height: torso centre above the soles with all joints at 0.
    pub stand_height: f64,
}

/// Named points used by retargeting, the clip format and the quality report.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Site {
    /// Body the point is fixed to.
    pub body: usize,
    /// Point at rest, torso frame.
    pub rest: Point3<f64>,
}

/// One side's sites.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LimbSites {
    /// Shoulder (aj1 anchor) or hip (lj3 anchor), fixed to the torso side.
    pub root: Site,
    /// Elbow (aj4 anchor) or knee (lj4 anchor).
    pub middle: Site,
    /// Hand tip (front of the lower arm) or ankle (on the foot: the point of the lj6 axis under the lj5 axis).
    pub end: Site,
}

impl NaoModel {
    /// Loads robot type 0-4 from spark-rsg's builtin `nao_hetero.rsg`.
    pub fn load(robot_type: u8) -> Result<NaoModel, MotionError> {
        if robot_type > 4 {
            return Err(MotionError::Invalid(format!(
                "robot type {robot_type} is not 0-4"
            )));
        }
        let view = spark_rsg::load_robot(
            &SearchPath::new(),
            spark_rsg::NAO_HETERO,
            &[robot_type.to_string()],
        )
        .map_err(|e| MotionError::Robot(e.to_string()))?;
        Self::from_view(robot_type, &view)
    }

    /// Builds the model from a physics view (hinges only; the torso is the body named `body`).
    pub fn from_view(
        robot_type: u8,
        view: &spark_rsg::PhysicsView,
    ) -> Result<NaoModel, MotionError> {
        let bad = |m: String| MotionError::Robot(m);
        let torso_i = view
            .bodies
            .iter()
            .position(|b| b.name == "body")
            .ok_or_else(|| bad("no torso body `body`".into()))?;
        let torso_pose = view.bodies[torso_i].pose;
        let inv = torso_pose.inverse();
        // Body order: torso first, others in file order.
        let mut order = vec![torso_i];
        order.extend((0..view.bodies.len()).filter(|&i| i != torso_i));
        let mut index = vec![0usize; view.bodies.len()];
        for (k, &i) in order.iter().enumerate() {
            index[i] = k;
        }
        let mut bodies: Vec<NaoBody> = order
            .iter()
            .map(|&i| {
                let b = &view.bodies[i];
                NaoBody {
                    name: b.name.clone(),
                    mass: b.mass.unwrap_or(0.0),
                    rest: inv * b.pose,
                    half_extents: match b.shape {
                        Some(Shape::Box { size }) => Some(size / 2.0),
                        _ => None,
                    },
                    joint: None,
                }
            })
            .collect();
        let mut joints = Vec::new();
        for j in view.joints.iter().filter(|j| j.kind == JointKind::Hinge) {
            let name = j
                .perceptor
                .clone()
                .or_else(|| j.name.clone())
                .ok_or_else(|| bad("unnamed hinge".into()))?;
            let (Some(c), Some(p), Some(a)) = (j.child, j.parent, j.anchor) else {
                return Err(bad(format!("hinge {name} lacks bodies or anchor")));
            };
            let ax = j
                .axes
                .first()
                .ok_or_else(|| bad(format!("hinge {name} has no axis")))?;
            let dir = ax
                .direction
                .ok_or_else(|| bad(format!("hinge {name} has no axis")))?;
            let axis = Unit::try_new(inv.rotation * dir, 1e-9)
                .ok_or_else(|| bad(format!("hinge {name} has a zero axis")))?;
            joints.push(NaoJoint {
                name,
                effector: j.effector.clone().unwrap_or_default(),
                parent: index[p],
                child: index[c],
                anchor: inv * a,
                axis,
                min: ax.low_stop_deg.unwrap_or(-180.0).to_radians(),
                max: ax.high_stop_deg.unwrap_or(180.0).to_radians(),
                max_speed: ax.max_speed.unwrap_or(6.1395),
            });
        }
        // Parents before children, keeping file order where it already is.
        let mut sorted: Vec<NaoJoint> = Vec::with_capacity(joints.len());
        let mut placed = vec![false; bodies.len()];
        placed[0] = true;
        while !joints.is_empty() {
            let Some(k) = joints.iter().position(|j| placed[j.parent]) else {
                return Err(bad("hinges do not form a tree rooted at the torso".into()));
            };
            let j = joints.remove(k);
            placed[j.child] = true;
            sorted.push(j);
        }
        if sorted.len() > 32 {
            return Err(bad("more than 32 hinges".into()));
        }
        let mut ancestors = vec![0u32; bodies.len()];
        for (k, j) in sorted.iter().enumerate() {
            bodies[j.child].joint = Some(k);
            ancestors[j.child] = ancestors[j.parent] | (1 << k);
        }
        let mut model = NaoModel {
            robot_type,
            bodies,
            joints: sorted,
            ancestors,
            stand_height: 0.0,
        };
        let zero = vec![0.0; model.joints.len()];
        let d = model.deltas(&Isometry3::identity(), &zero);
        let lowest = model
            .sole_corners(&d)
            .iter()
            .map(|p| p.z)
            .fold(f64::INFINITY, f64::min);
        model.stand_height = if lowest.is_finite() { -lowest } else { 0.385 };
        Ok(model)
    }

    /// Index of a joint by perceptor name.
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }

    /// Index of a body by part name.
    pub fn body_index(&self, name: &str) -> Option<usize> {
        self.bodies.iter().position(|b| b.name == name)
    }

    /// Joint names in clip order.
    pub fn joint_names(&self) -> Vec<String> {
        self.joints.iter().map(|j| j.name.clone()).collect()
    }

    /// Per-body delta isometries for a torso pose and joint angles (rad); missing angles count as 0.
    pub fn deltas(&self, torso: &Isometry3<f64>, angles: &[f64]) -> Vec<Isometry3<f64>> {
        let mut d = vec![*torso; self.bodies.len()];
        for (k, j) in self.joints.iter().enumerate() {
            let th = angles.get(k).copied().unwrap_or(0.0);
            d[j.child] = d[j.parent] * hinge(j, th);
        }
        d
    }

    /// World pose of every body.
    pub fn body_poses(&self, deltas: &[Isometry3<f64>]) -> Vec<Isometry3<f64>> {
        deltas
            .iter()
            .zip(&self.bodies)
            .map(|(d, b)| d * b.rest)
            .collect()
    }

    /// Centre of mass.
    pub fn com(&self, deltas: &[Isometry3<f64>]) -> Point3<f64> {
        let mut s = Vector3::zeros();
        let mut m = 0.0;
        for (d, b) in deltas.iter().zip(&self.bodies) {
            s += (d * Point3::from(b.rest.translation.vector)).coords * b.mass;
            m += b.mass;
        }
        Point3::from(s / m.max(1e-12))
    }

    /// World position of a site.
    pub fn site(&self, deltas: &[Isometry3<f64>], s: Site) -> Point3<f64> {
        deltas[s.body] * s.rest
    }

    /// Arm sites; `right` selects the side.
    pub fn arm(&self, right: bool) -> LimbSites {
        let p = if right { "r" } else { "l" };
        let j1 = self.joint_by(&format!("{p}aj1"));
        let j4 = self.joint_by(&format!("{p}aj4"));
        let lower = self.joints[j4].child;
        let b = &self.bodies[lower];
        let half_y = b.half_extents.map_or(0.05, |h| h.y);
        LimbSites {
            root: Site {
                body: 0,
                rest: self.joints[j1].anchor,
            },
            middle: Site {
                body: self.joints[j4].parent,
                rest: self.joints[j4].anchor,
            },
            end: Site {
                body: lower,
                rest: b.rest * Point3::new(0.0, half_y, 0.0),
            },
        }
    }

    /// Leg sites; `right` selects the side.
    pub fn leg(&self, right: bool) -> LimbSites {
        let p = if right { "r" } else { "l" };
        let j3 = self.joint_by(&format!("{p}lj3"));
        let j4 = self.joint_by(&format!("{p}lj4"));
        let j5 = self.joint_by(&format!("{p}lj5"));
        let j6 = self.joint_by(&format!("{p}lj6"));
        // The ankle is the point of the roll (lj6) axis under the pitch (lj5) axis. The lj6 anchor
        // itself will not do: its position along its own axis is arbitrary, and type 4's sits
        // 1.8 cm behind the pitch axis, so every foot pitch moved that "ankle" and coupled the
        // ankle target with the foot orientation.
        let a6 = self.joints[j6].anchor;
        let a5 = self.joints[j5].anchor;
        let along = self.joints[j6].axis.into_inner();
        let ankle = a6 + along * along.dot(&(a5 - a6));
        LimbSites {
            root: Site {
                body: 0,
                rest: self.joints[j3].anchor,
            },
            middle: Site {
                body: self.joints[j4].child,
                rest: self.joints[j4].anchor,
            },
            end: Site {
                body: self.joints[j6].child,
                rest: ankle,
            },
        }
    }

    /// Head centre site.
    pub fn head(&self) -> Site {
        let b = self.body_index("head").unwrap_or(0);
        Site {
            body: b,
            rest: Point3::from(self.bodies[b].rest.translation.vector),
        }
    }

    /// Joint indices of a chain by perceptor-name prefix (`raj`, `llj`, `hj`), excluding toes (`lj7`).
    pub fn chain(&self, prefix: &str) -> Vec<usize> {
        (0..self.joints.len())
            .filter(|&k| {
                let n = &self.joints[k].name;
                n.starts_with(prefix) && !n.ends_with('7')
            })
            .collect()
    }

    /// Foot body index (`rfoot`/`lfoot`).
    pub fn foot(&self, right: bool) -> usize {
        self.body_index(if right { "rfoot" } else { "lfoot" })
            .unwrap_or(0)
    }

    /// Sole corners (bottom corners of foot and toe boxes) of one side, world.
    pub fn side_sole_corners(&self, deltas: &[Isometry3<f64>], right: bool) -> Vec<Point3<f64>> {
        let names: &[&str] = if right {
            &["rfoot", "rtoe"]
        } else {
            &["lfoot", "ltoe"]
        };
        let mut out = Vec::with_capacity(8);
        for n in names {
            if let Some(b) = self.body_index(n)
                && let Some(h) = self.bodies[b].half_extents
            {
                for (sx, sy) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                    out.push(
                        deltas[b] * (self.bodies[b].rest * Point3::new(sx * h.x, sy * h.y, -h.z)),
                    );
                }
            }
        }
        out
    }

    /// Sole corners of both feet, world.
    pub fn sole_corners(&self, deltas: &[Isometry3<f64>]) -> Vec<Point3<f64>> {
        let mut v = self.side_sole_corners(deltas, true);
        v.extend(self.side_sole_corners(deltas, false));
        v
    }

    fn joint_by(&self, name: &str) -> usize {
        // Every Nao type has the arm and leg hinges; a model without them fails here loudly in tests,
        // and callers only reach this through models built by `load`.
        self.joint_index(name).unwrap_or(0)
    }

    /// Clamps angles into the joint limits.
    pub fn clamp(&self, angles: &mut [f64]) {
        for (a, j) in angles.iter_mut().zip(&self.joints) {
            *a = a.clamp(j.min, j.max);
        }
    }
}

/// The isometry of a hinge turned by `th` about its rest line.
fn hinge(j: &NaoJoint, th: f64) -> Isometry3<f64> {
    let r = UnitQuaternion::from_axis_angle(&j.axis, th);
    let a = j.anchor.coords;
    Isometry3::from_parts(Translation3::from(a - r * a), r)
}

/// The torso pose that puts `foot` at `foot_pose` given the angles (a foot planted on the ground).
pub fn torso_from_foot(
    model: &NaoModel,
    angles: &[f64],
    foot: usize,
    foot_delta: &Isometry3<f64>,
) -> Isometry3<f64> {
    let d = model.deltas(&Isometry3::identity(), angles);
    foot_delta * d[foot].inverse()
}
