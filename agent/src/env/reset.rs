//! Putting the robot at an episode's start frame, with Spark-RS's training extensions where the
//! server has them and with SimSpark's own trainer commands where it has not.
//!
//! * **Extensions** (`spark-server`): `(agent ... (move X Y Z YAW))` then `(setJoints ...
//!   (standing 1) (torso W X Y Z))` set the frame's joint angles and torso orientation with zero
//!   velocities. They are acknowledged before the agent's `(syn)` ([`TrainerLink::send`]), so
//!   they run in a defined cycle; the reset is confirmed by the perception (every joint within
//!   [`RESET_TOLERANCE_DEG`] of the frame) within [`RESET_WAIT_CYCLES`] cycles, or the
//!   episode fails with [`EnvError::ResetNotApplied`].
//! * **SimSpark's commands** (rcssserver3d and other servers that ignore `setJoints` and send no
//!   ground truth): `move` puts the torso upright at the spot with zero velocities; the robot's
//!   own motors then drive the joints to the frame (proportional control at the motors' top
//!   speed), `move` is sent again every [`REMOVE_EVERY`] cycles so the robot does not walk off or
//!   fall while its legs move, and once the joints are there a last `move` and
//!   [`SETTLE_CYCLES`] still cycles let it stand. What this cannot set is kept in
//!   [`ResetReport`]: the frame's torso tilt (the torso is upright instead) and whatever joint
//!   error is left after [`MOTOR_CYCLES`] cycles.
//!
//! The first reset of a connection finds out which kind of server it is: a server that never
//! sends ground truth (`mypos`, `myquat`) and does not show the `setJoints` pose has no
//! extensions.

use std::sync::Arc;

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use spark_protocol::trainer::Team;
use tracing::{info, warn};

use super::observation::Sensed;
use super::{Env, EnvError};
use crate::client::TrainerLink;

/// A reset is verified by the joint angles reaching the pose asked for within this (degrees).
/// The perception that shows the pose comes after one physics step from it, and a loaded
/// joint sags in that step: at the 13_29 squats' deeper frames the ankles are 1.7-3.2° off
/// then, every time for the same frame. A reset that did not land leaves the joints where the
/// last episode ended, mostly far further off.
pub const RESET_TOLERANCE_DEG: f64 = 5.0;
/// Without extensions: the motors have brought the joints to the frame within this (degrees).
pub const MOTOR_TOLERANCE_DEG: f64 = 1.5;
/// Cycles a reset gets to show in the perceptions (exact timing shows it in the first).
pub const RESET_WAIT_CYCLES: usize = 4;
/// Without extensions: longest time the motors get to reach the frame's joints (cycles, 3 s).
pub const MOTOR_CYCLES: usize = 150;
/// Without extensions: cycles between two `move`s while the joints travel.
pub const REMOVE_EVERY: usize = 10;
/// Without extensions: still cycles after the last `move`.
pub const SETTLE_CYCLES: usize = 10;
/// Without extensions: proportional gain driving the joints to the frame, 1/s.
const MOTOR_GAIN: f64 = 10.0;

/// Where episodes happen (x, y in the world): in the left team's own half, clear of the ball
/// on the centre spot and of the referee's kick-off rules (before kick-off a robot in the
/// opponents' half or the centre circle is moved). The clip's torso offset is added to it.
pub const TRAINING_SPOT: [f64; 2] = [-5.0, 0.0];

/// How the last episode was reset.
#[derive(Debug, Clone, PartialEq)]
pub enum ResetReport {
    /// With Spark-RS's extensions: the frame's pose exactly.
    Exact,
    /// With SimSpark's own trainer commands and the robot's motors.
    Trainer {
        /// Largest joint error left, degrees.
        joint_error_deg: f64,
        /// The frame's torso tilt, which was not set (the torso stood upright), degrees.
        tilt_not_set_deg: f64,
        /// Whether the server sends ground truth (without it, falls are judged by the tilt the
        /// agent estimates from GYR and ACC, and returns are estimates).
        ground_truth: bool,
    },
}

impl ResetReport {
    /// What could not be reset, in words (empty when everything was).
    pub fn limitations(&self) -> Vec<String> {
        match self {
            ResetReport::Exact => Vec::new(),
            ResetReport::Trainer {
                joint_error_deg,
                tilt_not_set_deg,
                ground_truth,
            } => {
                let mut v = vec![
                    "the server has no setJoints: episodes reset with SimSpark's (agent ... (move ...)) and the robot's own motors".to_string(),
                    format!("torso tilt of the start frame not set ({tilt_not_set_deg:.1}°): the robot starts upright"),
                    format!("joints within {joint_error_deg:.1}° of the start frame, at rest"),
                ];
                if !ground_truth {
                    v.push("no ground truth (mypos/myquat): falls judged by the torso tilt estimated from GYR and ACC, returns are estimates".into());
                }
                v
            }
        }
    }
}

impl Env {
    /// The pose the start frame asks for in the world (the clip's torso at the training spot).
    pub(super) fn start_pose(&self) -> Isometry3<f64> {
        let frame = &self.reference.frames[self.start];
        let p = frame.torso.translation.vector;
        Isometry3::from_parts(
            Translation3::new(TRAINING_SPOT[0] + p.x, TRAINING_SPOT[1] + p.y, p.z),
            frame.torso.rotation,
        )
    }

    /// Resets to `self.start` with whatever the server offers; returns the first state.
    pub(super) fn put_at_start(&mut self) -> Result<Sensed, EnvError> {
        if self.extensions != Some(false) {
            match self.reset_with_extensions()? {
                (Ok(s), _) => {
                    self.extensions = Some(true);
                    self.last_reset = Some(ResetReport::Exact);
                    return Ok(s);
                }
                (Err(_), saw_truth) if self.extensions.is_none() && !saw_truth => {
                    warn!(
                        "the server shows neither setJoints nor ground truth: resetting with SimSpark's trainer commands"
                    );
                    self.extensions = Some(false);
                }
                (Err(miss), _) => return Err(miss),
            }
        }
        self.reset_with_motors()
    }

    /// The extensions' reset; `(the state, or why the pose did not show; whether any
    /// perception carried ground truth)`.
    fn reset_with_extensions(&mut self) -> Result<(Result<Sensed, EnvError>, bool), EnvError> {
        let reference = Arc::clone(&self.reference);
        let frame = &reference.frames[self.start];
        let start = self.start_pose();
        let q = frame.torso.rotation.quaternion();
        let angles: Vec<(String, f64)> = self
            .joints
            .iter()
            .zip(&frame.angles)
            .map(|(n, a)| (n.clone(), a.to_degrees()))
            .collect();
        let t = start.translation.vector;
        let pose = TrainerLink::pose_commands(
            Team::Left,
            i64::from(self.config.handshake.unum),
            [t.x, t.y, t.z],
            reference.yaw_deg(self.start),
            &angles,
            Some([q.w, q.i, q.j, q.k]),
        );
        let hold = vec![0.0; self.joints.len()];
        let mut saw_truth = false;
        // Acknowledged (Spark-RS), the commands run in the cycle the next `(syn)` ends: the
        // next perception shows them with exact timing, the one after with SimSpark's. No
        // sleep and no second try, so a seeded run resets in the same cycle every time.
        self.send_trainer(&pose)?;
        let mut closest = (f64::INFINITY, 0);
        for _ in 0..RESET_WAIT_CYCLES {
            let (p, _) = self.exchange(&hold)?;
            let s = Sensed::read(&p, &self.joints, None, Some(&start))?;
            saw_truth |= s.truth;
            let (error, joint) = worst_joint(&s.angles, &frame.angles);
            if error < RESET_TOLERANCE_DEG {
                return Ok((Ok(s), saw_truth));
            }
            if error < closest.0 {
                closest = (error, joint);
            }
        }
        let miss = EnvError::ResetNotApplied {
            cycles: RESET_WAIT_CYCLES,
            start: self.start,
            joint: self.joints[closest.1].clone(),
            error_deg: closest.0,
        };
        Ok((Err(miss), saw_truth))
    }

    /// SimSpark's reset: `move`, the motors to the frame's joints, `move` again, stand still.
    fn reset_with_motors(&mut self) -> Result<Sensed, EnvError> {
        let reference = Arc::clone(&self.reference);
        let frame = &reference.frames[self.start];
        let start = self.start_pose();
        let yaw = reference.yaw_deg(self.start);
        let upright = Isometry3::from_parts(
            start.translation,
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw.to_radians()),
        );
        let t = start.translation.vector;
        let unum = i64::from(self.config.handshake.unum);
        let place = TrainerLink::move_command(Team::Left, unum, [t.x, t.y, t.z], yaw);
        let max: Vec<f64> = reference.model.joints.iter().map(|j| j.max_speed).collect();
        let mut q = None::<Vec<f64>>;
        for k in 0..MOTOR_CYCLES {
            if k % REMOVE_EVERY == 0 {
                self.send_trainer(std::slice::from_ref(&place))?;
            }
            let v: Vec<f64> = match &q {
                Some(q) => q
                    .iter()
                    .zip(&frame.angles)
                    .zip(&max)
                    .map(|((a, b), m)| (MOTOR_GAIN * (b - a)).clamp(-m, *m))
                    .collect(),
                None => vec![0.0; self.joints.len()],
            };
            let (p, _) = self.exchange(&v)?;
            let s = Sensed::read(&p, &self.joints, None, Some(&upright))?;
            let done = max_error_deg(&s.angles, &frame.angles) < MOTOR_TOLERANCE_DEG;
            q = Some(s.angles);
            if done {
                break;
            }
        }
        self.send_trainer(std::slice::from_ref(&place))?;
        let hold = vec![0.0; self.joints.len()];
        let (p, _) = self.exchange(&hold)?;
        let mut s = Sensed::read(&p, &self.joints, None, Some(&upright))?;
        for _ in 1..SETTLE_CYCLES {
            let (p, _) = self.exchange(&hold)?;
            s = Sensed::read(&p, &self.joints, None, Some(&upright))?;
        }
        let report = ResetReport::Trainer {
            joint_error_deg: max_error_deg(&s.angles, &frame.angles),
            tilt_not_set_deg: (frame.torso.rotation * Vector3::z())
                .z
                .clamp(-1.0, 1.0)
                .acos()
                .to_degrees(),
            ground_truth: s.truth,
        };
        if !matches!(self.last_reset, Some(ResetReport::Trainer { .. })) {
            info!(
                "reset without extensions: {}",
                report.limitations().join("; ")
            );
        }
        self.last_reset = Some(report);
        Ok(s)
    }
}

/// Largest difference between two angle rows, degrees.
fn max_error_deg(a: &[f64], b: &[f64]) -> f64 {
    worst_joint(a, b).0
}

/// Largest difference between two angle rows (degrees) and the index where it is.
fn worst_joint(a: &[f64], b: &[f64]) -> (f64, usize) {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs().to_degrees())
        .enumerate()
        .fold((0.0, 0), |w, (i, e)| if e > w.0 { (e, i) } else { w })
}
