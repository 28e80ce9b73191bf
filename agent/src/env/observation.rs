//! What the policy sees: the robot's state read from a perception, normalised to roughly
//! [-1, 1], and the clip's phase and next target.
//!
//! The actor sees only what SimSpark's perceptors send (joints, GYR, ACC, FRP, time), so a
//! policy learned here runs on the competition server; the critic (training only) also sees the
//! server's ground truth. An observation is the actor's part followed by the critic's extra part:
//!
//! | slot | values | scale | who |
//! |---|---|---|---|
//! | joint angles | J (model order) | rad / π | actor |
//! | joint velocities | J | (rad/s) / 7 (the motors' top speed is about 7 rad/s) | actor |
//! | target error | J | (next reference angle − angle) rad / π | actor |
//! | gyro | 3 | (deg/s) / 200 | actor |
//! | accelerometer | 3 | (m/s²) / 10 | actor |
//! | up axis in the torso frame, estimated from GYR and ACC ([`super::attitude`]) | 3 | unit vector | actor |
//! | foot forces | 2 | vertical force (N) / 25 N, left then right | actor |
//! | phase | 3 | sin 2πφ, cos 2πφ, φ | actor |
//! | torso height (ground truth) | 1 | (z − 0.35 m) / 0.1 m | critic |
//! | up axis in the torso frame (ground truth) | 3 | unit vector | critic |
//!
//! Joint velocities are finite differences of consecutive perceptions (the Nao has no joint
//! velocity sensor). Without ground truth (a server that does not send `mypos`/`myquat`) the
//! critic's part holds the estimate and the reference's height instead.

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};
use spark_protocol::agent::Perception;

use super::attitude::Attitude;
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
    /// Torso pose: the server's ground truth when it sends it ([`Sensed::truth`]); otherwise the
    /// estimated tilt at the last known place.
    pub torso: Isometry3<f64>,
    /// Whether `torso` is the server's ground truth.
    pub truth: bool,
    /// The torso's tilt estimated from GYR and ACC.
    pub attitude: Attitude,
    /// Vertical foot forces, N, left then right (0 off the ground).
    pub foot_force: [f64; 2],
}

impl Sensed {
    /// Reads the state; `joints` are the perceptor names in model order, `previous` the
    /// last state of the same episode (for velocities and the attitude estimate). Without a
    /// previous state the estimate starts at `start` (the pose an episode was reset to), or at
    /// the accelerometer's reading.
    pub fn read(
        p: &Perception,
        joints: &[String],
        previous: Option<&Sensed>,
        start: Option<&Isometry3<f64>>,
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
        let attitude = match (previous, start) {
            (Some(prev), _) => {
                let mut a = prev.attitude;
                a.update(gyro, acc, (time - prev.time).max(0.0));
                a
            }
            (None, Some(pose)) => Attitude::of_orientation(&pose.rotation),
            (None, None) => Attitude::from_acc(acc),
        };
        let (torso, truth) = match p.ground_truth() {
            Some(t) => {
                let [w, x, y, z] = t.orientation;
                let [px, py, pz] = t.position;
                let torso = Isometry3::from_parts(
                    Translation3::new(px, py, pz),
                    UnitQuaternion::from_quaternion(Quaternion::new(w, x, y, z)),
                );
                (torso, true)
            }
            None => {
                let place = previous
                    .map(|s| s.torso.translation)
                    .or(start.map(|s| s.translation))
                    .unwrap_or_else(|| Translation3::new(0.0, 0.0, 0.0));
                (Isometry3::from_parts(place, attitude.orientation()), false)
            }
        };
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
            truth,
            attitude,
            foot_force,
        })
    }

    /// Torso height, m.
    pub fn height(&self) -> f64 {
        self.torso.translation.vector.z
    }

    /// Angle between the torso's up axis and the vertical, degrees (ground truth, or the
    /// estimate without it).
    pub fn tilt_deg(&self) -> f64 {
        let up = self.torso.rotation * Vector3::z();
        up.z.clamp(-1.0, 1.0).acos().to_degrees()
    }
}

/// Values of the critic's extra part.
pub const PRIVILEGED_LEN: usize = 4;

/// Length of the actor's part of the observation for `joints` joints.
pub fn actor_observation_len(joints: usize) -> usize {
    3 * joints + 3 + 3 + 3 + 2 + 3
}

/// Length of the whole observation (the actor's part and the critic's) for `joints` joints.
pub fn observation_len(joints: usize) -> usize {
    actor_observation_len(joints) + PRIVILEGED_LEN
}

/// Writes the normalised observation into `out` (cleared first): the actor's part, then the
/// critic's. `reference_height` stands in for the torso height when the server sends no ground
/// truth.
pub fn observe(
    s: &Sensed,
    next_target: &[f64],
    phase: f64,
    reference_height: f64,
    out: &mut Vec<f32>,
) {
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
    let up = s.attitude.up();
    out.extend([up.x as f32, up.y as f32, up.z as f32]);
    out.extend(
        s.foot_force
            .iter()
            .map(|f| (f / 25.0).clamp(-5.0, 5.0) as f32),
    );
    let angle = 2.0 * PI * phase;
    out.extend([angle.sin() as f32, angle.cos() as f32, phase as f32]);
    // The critic's part.
    let height = if s.truth {
        s.height()
    } else {
        reference_height
    };
    out.push(((height - 0.35) / 0.1).clamp(-5.0, 5.0) as f32);
    let up = s.torso.rotation.inverse() * Vector3::z();
    out.extend([up.x as f32, up.y as f32, up.z as f32]);
}
