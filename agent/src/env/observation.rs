//! What the policy sees: the robot's state read from a perception, normalised to roughly
//! [-1, 1], and the clip's phase and next target.
//!
//! | slot | values | scale |
//! |---|---|---|
//! | joint angles | J (model order) | rad / π |
//! | joint velocities | J | (rad/s) / 7 (the motors' top speed is about 7 rad/s) |
//! | target error | J | (next reference angle − angle) rad / π |
//! | gyro | 3 | (deg/s) / 200 |
//! | accelerometer | 3 | (m/s²) / 10 |
//! | torso height | 1 | (z − 0.35 m) / 0.1 m |
//! | up axis in the torso frame | 3 | unit vector |
//! | foot forces | 2 | vertical force (N) / 25 N, left then right |
//! | phase | 3 | sin 2πφ, cos 2πφ, φ |
//!
//! Joint velocities are finite differences of consecutive perceptions (the Nao has no joint
//! velocity sensor). Height and orientation come from the server's ground truth.

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};
use spark_protocol::agent::Perception;

use crate::client::ClientError;

/// The state of the robot in one perception.
#[derive(Debug, Clone, PartialEq)]
pub struct Sensed {
    /// Simulation time, s.
    pub time: f64,
    /// Joint angles, rad, model order.
    pub angles: Vec<f64>,
    /// Joint velocities, rad/s (0 at the first perception of an episode).
    pub velocities: Vec<f64>,
    /// Gyro, deg/s.
    pub gyro: [f64; 3],
    /// Accelerometer, m/s².
    pub acc: [f64; 3],
    /// Torso pose (ground truth).
    pub torso: Isometry3<f64>,
    /// Vertical foot forces, N, left then right (0 off the ground).
    pub foot_force: [f64; 2],
}

impl Sensed {
    /// Reads the state; `joints` are the perceptor names in model order, `previous` the
    /// last state of the same episode (for velocities).
    pub fn read(
        p: &Perception,
        joints: &[String],
        previous: Option<&Sensed>,
    ) -> Result<Sensed, ClientError> {
        let missing = |what: &str| ClientError::Incomplete(format!("no {what}"));
        let time = p.time().ok_or_else(|| missing("time"))?;
        let mut angles = Vec::with_capacity(joints.len());
        for name in joints {
            let deg = p
                .joint_angle(name)
                .ok_or_else(|| missing(&format!("HJ {name}")))?;
            angles.push(deg.to_radians());
        }
        let gyro = p.gyro().ok_or_else(|| missing("GYR"))?.value;
        let acc = p.accelerometer().ok_or_else(|| missing("ACC"))?.value;
        let truth = p.ground_truth().ok_or_else(|| {
            missing("ground truth (mypos, myquat): is the server's ground truth on?")
        })?;
        let [w, x, y, z] = truth.orientation;
        let [px, py, pz] = truth.position;
        let torso = Isometry3::from_parts(
            Translation3::new(px, py, pz),
            UnitQuaternion::from_quaternion(Quaternion::new(w, x, y, z)),
        );
        let mut foot_force = [0.0; 2];
        for f in p.force_resistances() {
            match f.name.as_str() {
                "lf" => foot_force[0] = f.force[2],
                "rf" => foot_force[1] = f.force[2],
                _ => {}
            }
        }
        let velocities = match previous {
            Some(prev) if time > prev.time => angles
                .iter()
                .zip(&prev.angles)
                .map(|(a, b)| (a - b) / (time - prev.time))
                .collect(),
            _ => vec![0.0; angles.len()],
        };
        Ok(Sensed {
            time,
            angles,
            velocities,
            gyro,
            acc,
            torso,
            foot_force,
        })
    }

    /// Torso height, m.
    pub fn height(&self) -> f64 {
        self.torso.translation.vector.z
    }

    /// Angle between the torso's up axis and the vertical, degrees.
    pub fn tilt_deg(&self) -> f64 {
        let up = self.torso.rotation * Vector3::z();
        up.z.clamp(-1.0, 1.0).acos().to_degrees()
    }
}

/// Length of the observation vector for `joints` joints.
pub fn observation_len(joints: usize) -> usize {
    3 * joints + 3 + 3 + 1 + 3 + 2 + 3
}

/// Writes the normalised observation into `out` (cleared first).
pub fn observe(s: &Sensed, next_target: &[f64], phase: f64, out: &mut Vec<f32>) {
    use std::f64::consts::PI;
    out.clear();
    out.extend(s.angles.iter().map(|a| (a / PI) as f32));
    out.extend(
        s.velocities
            .iter()
            .map(|v| (v / 7.0).clamp(-3.0, 3.0) as f32),
    );
    out.extend(
        next_target
            .iter()
            .zip(&s.angles)
            .map(|(t, a)| ((t - a) / PI) as f32),
    );
    out.extend(s.gyro.iter().map(|g| (g / 200.0).clamp(-5.0, 5.0) as f32));
    out.extend(s.acc.iter().map(|a| (a / 10.0).clamp(-5.0, 5.0) as f32));
    out.push(((s.height() - 0.35) / 0.1).clamp(-5.0, 5.0) as f32);
    let up = s.torso.rotation.inverse() * Vector3::z();
    out.extend([up.x as f32, up.y as f32, up.z as f32]);
    out.extend(
        s.foot_force
            .iter()
            .map(|f| (f / 25.0).clamp(-5.0, 5.0) as f32),
    );
    let angle = 2.0 * PI * phase;
    out.extend([angle.sin() as f32, angle.cos() as f32, phase as f32]);
}
