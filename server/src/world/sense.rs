//! Perceptor readout (§2.2): GYR, ACC, HJ/UJ, FRP in the model's scene pre-order, computed as
//! SimSpark's perceptors compute them (in `float`, from the ODE state).
//!
//! The order is not hard-coded: the builder sorts the model's perceptors by scene node, which
//! for the Nao gives SimSpark's GYR, ACC, hj1, hj2, [See], raj1..4, laj1..4, rlj1..5, FRP rf,
//! rlj6, [FRP rf1, rlj7], llj1..5, FRP lf, llj6, [FRP lf1, llj7].

use nalgebra::{Matrix3, Vector3};
use spark_protocol::agent::{ForceResistance, HingeJoint, Percept, UniversalJoint, Vector3Sensor};

use super::robot::{Kind, Robot, SenseItem};
use super::{GRAVITY_Z, RobotSense};
use spark_physics::Dynamics;

fn m32(m: &Matrix3<f64>) -> Matrix3<f32> {
    m.map(|v| v as f32)
}

fn to64(v: Vector3<f32>) -> [f64; 3] {
    [f64::from(v.x), f64::from(v.y), f64::from(v.z)]
}

/// The robot's percepts after the last step.
pub(crate) fn sense(d: &Dynamics, robot: &Robot) -> RobotSense {
    let mut percepts = Vec::with_capacity(robot.items.len());
    let mut vision_slot = None;
    for item in &robot.items {
        match item {
            SenseItem::Gyro { name, link } => {
                let b = d.body(robot.links[*link].body);
                let w = m32(&b.rot).transpose() * b.ang_vel.map(|v| v as f32);
                percepts.push(Percept::Gyro(Vector3Sensor {
                    name: name.clone(),
                    value: to64(w).map(f64::to_degrees),
                }));
            }
            SenseItem::Acc { name, .. } => percepts.push(Percept::Accelerometer(Vector3Sensor {
                name: name.clone(),
                value: robot.acc.value,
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
                        .map(|&i| {
                            let dof = &robot.dofs[i];
                            f64::from(d.joint_angle(dof.joint, dof.axis).to_degrees() as f32)
                        })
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
        torso: robot.torso_pose(d),
    }
}

impl Robot {
    /// SimSpark's accelerometer sample: `R⁻¹ ((v − v_last)/dt − g)` in `float`, with the
    /// body's velocity and orientation now.
    pub(crate) fn sample_acc(&mut self, d: &Dynamics, dt: f64) {
        if std::mem::take(&mut self.acc.skip) {
            return;
        }
        let b = d.body(self.links[self.acc.link].body);
        let vel = b.lin_vel.map(|v| v as f32);
        let g = Vector3::new(0.0, 0.0, GRAVITY_Z as f32);
        let a = (vel - self.acc.last_vel) / dt as f32 - g;
        self.acc.last_vel = vel;
        self.acc.value = to64(m32(&b.rot).transpose() * a);
    }

    /// The accelerometer after a teleport in exact timing: the velocity history restarts at
    /// the (zero) velocity now, so the next sample is that step's acceleration alone.
    pub(crate) fn restart_acc(&mut self, d: &Dynamics) {
        let b = d.body(self.links[self.acc.link].body);
        self.acc.last_vel = b.lin_vel.map(|v| v as f32);
        self.acc.value = [0.0, 0.0, -GRAVITY_Z];
    }

    /// Clears the force resistance perceptors' contacts before a step (SimSpark clears them in
    /// pre-physics).
    pub(crate) fn clear_touches(&mut self) {
        for frp in &mut self.frps {
            frp.touches.clear();
        }
    }

    /// SimSpark's `ForceResistancePerceptor::Percept` after a step: no contact → no FRP;
    /// otherwise the summed force on the foot and the contact points weighted by each force's
    /// magnitude, in the foot's frame after the step, summed in `float`; a zero sum repeats
    /// the previous values.
    pub(crate) fn finish_frp(&mut self, d: &Dynamics) {
        for frp in &mut self.frps {
            if frp.touches.is_empty() {
                frp.present = false;
                frp.point = [0.0; 3];
                frp.force = [0.0; 3];
                continue;
            }
            frp.present = true;
            let mut force = Vector3::<f32>::zeros();
            let mut center = Vector3::<f32>::zeros();
            let mut sum = 0.0f32;
            for (pos, f) in frp.touches.iter().rev() {
                let f = f.map(|v| v as f32);
                let len = f.norm();
                force += f;
                center += pos.map(|v| v as f32) * len;
                sum += len;
            }
            if sum != 0.0 {
                let b = d.body(self.links[frp.link].body);
                let rt = m32(&b.rot).transpose();
                let c = rt * (center / sum - b.pos.map(|v| v as f32));
                frp.point = to64(c);
                frp.force = to64(rt * force);
            }
        }
    }
}
