//! A kinematic stand-in for the physics world: joints integrate their commanded velocity
//! exactly, the torso never moves on its own. It lets the loop's timing (sync, lag,
//! determinism, churn) be tested in milliseconds and without rapier; it is not a simulation.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use smol_str::SmolStr;
use spark_protocol::agent::{ForceResistance, HingeJoint, Percept, Vector3Sensor};
use spark_rsg::PhysicsView;
use spark_rsg::robot::JointKind;

use super::physics::{Physics, Sense};

/// SimSpark's joint speed limit (§3.2).
const MAX_SPEED: f64 = 6.1395;
/// Torso height of a standing type-0 Nao.
const TORSO_Z: f64 = 0.385;

/// Why the kinematic world refused a call.
#[derive(Debug, thiserror::Error, PartialEq, Eq)]
pub enum KinematicError {
    /// No joint effector of that name on this robot.
    #[error("no effector named {0:?}")]
    UnknownEffector(String),
    /// No joint perceptor or effector of that name.
    #[error("no joint named {0:?}")]
    UnknownJoint(String),
    /// The model has no hinge joints (not a robot).
    #[error("the scene has no joints")]
    NotARobot,
}

#[derive(Debug, Clone)]
struct KJoint {
    perceptor: SmolStr,
    effector: SmolStr,
    angle: f64,
    velocity: f64,
    low: f64,
    high: f64,
    max_speed: f64,
}

#[derive(Debug, Clone)]
struct KRobot {
    joints: Vec<KJoint>,
    torso: Isometry3<f64>,
}

/// The kinematic world (see the module doc).
#[derive(Debug, Default)]
pub struct KinematicWorld {
    robots: Vec<Option<KRobot>>,
}

impl KinematicWorld {
    /// An empty world.
    pub fn new() -> Self {
        Self::default()
    }

    /// Robots in the world.
    pub fn robot_count(&self) -> usize {
        self.robots.iter().flatten().count()
    }

    fn robot(&self, id: usize) -> Option<&KRobot> {
        self.robots.get(id).and_then(Option::as_ref)
    }

    fn robot_mut(&mut self, id: usize) -> Option<&mut KRobot> {
        self.robots.get_mut(id).and_then(Option::as_mut)
    }
}

fn pose(x: f64, y: f64, z: f64, yaw_deg: f64) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw_deg.to_radians()),
    )
}

impl Physics for KinematicWorld {
    type Robot = usize;
    type Error = KinematicError;

    fn spawn_robot(
        &mut self,
        model: &PhysicsView,
        x: f64,
        y: f64,
        yaw_deg: f64,
    ) -> Result<usize, KinematicError> {
        let joints: Vec<KJoint> = model
            .joints
            .iter()
            .filter(|j| j.kind == JointKind::Hinge)
            .filter_map(|j| {
                let axis = j.axes.first();
                Some(KJoint {
                    perceptor: SmolStr::new(j.perceptor.as_deref()?),
                    effector: SmolStr::new(j.effector.as_deref()?),
                    angle: 0.0,
                    velocity: 0.0,
                    low: axis
                        .and_then(|a| a.low_stop_deg)
                        .unwrap_or(-180.0)
                        .to_radians(),
                    high: axis
                        .and_then(|a| a.high_stop_deg)
                        .unwrap_or(180.0)
                        .to_radians(),
                    max_speed: axis.and_then(|a| a.max_speed).unwrap_or(MAX_SPEED),
                })
            })
            .collect();
        if joints.is_empty() {
            return Err(KinematicError::NotARobot);
        }
        self.robots.push(Some(KRobot {
            joints,
            torso: pose(x, y, TORSO_Z, yaw_deg),
        }));
        Ok(self.robots.len() - 1)
    }

    fn remove_robot(&mut self, robot: usize) {
        if let Some(slot) = self.robots.get_mut(robot) {
            *slot = None;
        }
    }

    fn place_standing(&mut self, robot: usize, x: f64, y: f64, yaw_deg: f64) {
        if let Some(r) = self.robot_mut(robot) {
            r.torso = pose(x, y, TORSO_Z, yaw_deg);
        }
    }

    fn translate_torso(&mut self, robot: usize, pos: [f64; 3]) {
        if let Some(r) = self.robot_mut(robot) {
            r.torso.translation = Translation3::new(pos[0], pos[1], pos[2]);
        }
    }

    fn move_torso(&mut self, robot: usize, pos: [f64; 3], rot_deg: f64) {
        if let Some(r) = self.robot_mut(robot) {
            r.torso = pose(pos[0], pos[1], pos[2], rot_deg);
        }
    }

    fn set_hinge_velocity(
        &mut self,
        robot: usize,
        effector: &str,
        rad_s: f64,
    ) -> Result<(), KinematicError> {
        let joint = self
            .robot_mut(robot)
            .and_then(|r| r.joints.iter_mut().find(|j| j.effector == effector))
            .ok_or_else(|| KinematicError::UnknownEffector(effector.to_owned()))?;
        joint.velocity = rad_s.clamp(-joint.max_speed, joint.max_speed);
        Ok(())
    }

    fn set_universal_velocity(
        &mut self,
        _robot: usize,
        effector: &str,
        _rad_s: [f64; 2],
    ) -> Result<(), KinematicError> {
        Err(KinematicError::UnknownEffector(effector.to_owned()))
    }

    fn set_joint_angles(
        &mut self,
        robot: usize,
        angles: &[(&str, f64)],
        _standing: bool,
    ) -> Result<(), KinematicError> {
        let r = self
            .robot_mut(robot)
            .ok_or_else(|| KinematicError::UnknownJoint(String::new()))?;
        for (name, _) in angles {
            if !r
                .joints
                .iter()
                .any(|j| j.perceptor == *name || j.effector == *name)
            {
                return Err(KinematicError::UnknownJoint((*name).to_owned()));
            }
        }
        for (name, angle) in angles {
            for j in r
                .joints
                .iter_mut()
                .filter(|j| j.perceptor == *name || j.effector == *name)
            {
                j.angle = angle.clamp(j.low, j.high);
                j.velocity = 0.0;
            }
        }
        Ok(())
    }

    fn step(&mut self) {
        for r in self.robots.iter_mut().flatten() {
            for j in &mut r.joints {
                j.angle = (j.angle + j.velocity * 0.02).clamp(j.low, j.high);
            }
        }
    }

    fn sense(&self, robot: usize) -> Sense {
        let Some(r) = self.robot(robot) else {
            return Sense {
                percepts: Vec::new(),
                vision_slot: 0,
                torso: Isometry3::identity(),
            };
        };
        let mut percepts = vec![
            Percept::Gyro(Vector3Sensor {
                name: SmolStr::new_static("torso"),
                value: [0.0; 3],
            }),
            Percept::Accelerometer(Vector3Sensor {
                name: SmolStr::new_static("torso"),
                value: [0.0, 0.0, 9.81],
            }),
        ];
        let mut vision_slot = percepts.len();
        for j in &r.joints {
            percepts.push(Percept::HingeJoint(HingeJoint {
                name: j.perceptor.clone(),
                angle: j.angle.to_degrees(),
            }));
            if j.perceptor == "hj2" {
                vision_slot = percepts.len();
            }
            let foot = match j.perceptor.as_str() {
                "rlj5" => Some("rf"),
                "llj5" => Some("lf"),
                _ => None,
            };
            if let Some(foot) = foot {
                percepts.push(Percept::ForceResistance(ForceResistance {
                    name: SmolStr::new_static(foot),
                    point: [0.0, -0.01, -0.01],
                    force: [0.0, 0.0, 22.59],
                }));
            }
        }
        Sense {
            percepts,
            vision_slot,
            torso: r.torso,
        }
    }
}
