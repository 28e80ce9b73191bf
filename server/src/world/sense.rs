//! Perceptor readout (§2.2): GYR, ACC, HJ/UJ, FRP in the model's scene pre-order.
//!
//! The order is not hard-coded: the builder sorts the model's perceptors by scene node, which
//! for the Nao gives SimSpark's GYR, ACC, hj1, hj2, [See], raj1..4, laj1..4, rlj1..5, FRP rf,
//! rlj6, [FRP rf1, rlj7], llj1..5, FRP lf, llj6, [FRP lf1, llj7].

use nalgebra::Vector3;
use rapier3d::prelude::*;
use spark_protocol::agent::{ForceResistance, HingeJoint, Percept, UniversalJoint, Vector3Sensor};

use super::convert::{pose_from_r, vec_from_r};
use super::robot::{Kind, Robot, SenseItem};
use super::{GRAVITY_Z, RobotSense, contact};

/// The robot's percepts after the last step.
pub(crate) fn sense(phys: &PhysicsWorld, robot: &Robot) -> RobotSense {
    let mut percepts = Vec::with_capacity(robot.items.len());
    let mut vision_slot = None;
    for item in &robot.items {
        match item {
            SenseItem::Gyro { name, link } => {
                let rb = &phys.bodies[robot.links[*link].handle];
                let rot = pose_from_r(rb.position()).rotation;
                let w = rot.inverse() * vec_from_r(rb.angvel());
                percepts.push(Percept::Gyro(Vector3Sensor {
                    name: name.clone(),
                    value: [w.x, w.y, w.z].map(f64::to_degrees),
                }));
            }
            SenseItem::Acc { name, .. } => percepts.push(Percept::Accelerometer(Vector3Sensor {
                name: name.clone(),
                value: robot.acc,
            })),
            SenseItem::Joint(j) => {
                let joint = &robot.joints[*j];
                let Some(name) = joint.perceptor.clone() else {
                    continue;
                };
                let angle = |k: usize| {
                    joint
                        .dofs
                        .get(k)
                        .map(|&d| Robot::dof_state(phys, &robot.dofs[d]).0.to_degrees())
                        .unwrap_or(0.0)
                };
                match joint.kind {
                    Kind::Hinge => percepts.push(Percept::HingeJoint(HingeJoint {
                        name,
                        angle: angle(0),
                    })),
                    Kind::Universal => percepts.push(Percept::UniversalJoint(UniversalJoint {
                        name,
                        angle1: angle(0),
                        angle2: angle(1),
                    })),
                    Kind::Fixed => {}
                }
            }
            SenseItem::Frp(f) => {
                let frp = &robot.frps[*f];
                if frp.present {
                    percepts.push(Percept::ForceResistance(ForceResistance {
                        name: frp.name.clone(),
                        point: frp.point,
                        force: frp.force,
                    }));
                }
            }
            SenseItem::Vision => {
                vision_slot.get_or_insert(percepts.len());
            }
        }
    }
    RobotSense {
        vision_slot: vision_slot.unwrap_or(percepts.len()),
        percepts,
        torso: robot.torso_pose(phys),
    }
}

impl Robot {
    /// Clears what a cycle accumulates.
    pub(crate) fn begin_cycle(&mut self) {
        for frp in &mut self.frps {
            frp.f_sum = Vector3::zeros();
            frp.p_sum = Vector3::zeros();
            frp.w_sum = 0.0;
        }
    }

    /// Finishes a cycle of `dt` seconds in `substeps` steps: FRP values and the accelerometer,
    /// (v − v_prev)/dt − g in the sensor body's frame (reported one cycle late if `lag`).
    pub(crate) fn end_cycle(&mut self, phys: &PhysicsWorld, dt: f64, substeps: usize, lag: bool) {
        contact::finish_frp(phys, self, substeps);
        let rb = &phys.bodies[self.links[self.acc_link].handle];
        let v = vec_from_r(rb.linvel());
        let a = (v - self.prev_linvel) / dt - Vector3::new(0.0, 0.0, GRAVITY_Z);
        let a = pose_from_r(rb.position()).rotation.inverse() * a;
        let new = [a.x, a.y, a.z];
        self.acc = if lag { self.acc_prev } else { new };
        self.acc_prev = new;
        self.prev_linvel = v;
    }

    /// Forget motion history after a teleport: the accelerometer reads rest, FRP nothing.
    pub(crate) fn reset_history(&mut self) {
        self.prev_linvel = Vector3::zeros();
        let rest = [0.0, 0.0, -GRAVITY_Z];
        self.acc = rest;
        self.acc_prev = rest;
    }
}
