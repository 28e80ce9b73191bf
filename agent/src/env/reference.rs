//! The reference motion: a clip turned into what the rewards and the controller compare
//! against, frame by frame, in the model's joint order.

use nalgebra::{Isometry3, Point3, Vector3};
use spark_motions::clip::Clip;
use spark_motions::nao::NaoModel;

/// Joints that move less than this over a clip (degrees) are held, not learned.
const ACTIVE_RANGE_DEG: f64 = 1.0;

/// Kinematic features of one pose, shared by the reference and the robot.
#[derive(Debug, Clone, PartialEq)]
pub struct PoseFeatures {
    /// Hands and ankles relative to the torso centre, world axes (m): left hand, right hand,
    /// left foot, right foot.
    pub effectors: [Vector3<f64>; 4],
    /// Centre of mass relative to the midpoint of the ankles, world axes (m).
    pub com: Vector3<f64>,
}

impl PoseFeatures {
    /// The features of the model in pose `torso` with `angles` (rad, model order).
    pub fn of(model: &NaoModel, torso: &Isometry3<f64>, angles: &[f64]) -> PoseFeatures {
        let d = model.deltas(torso, angles);
        let origin = Point3::from(torso.translation.vector);
        let site = |s| model.site(&d, s);
        let left_foot = site(model.leg(false).end);
        let right_foot = site(model.leg(true).end);
        let feet_mid = Point3::from((left_foot.coords + right_foot.coords) / 2.0);
        PoseFeatures {
            effectors: [
                site(model.arm(false).end) - origin,
                site(model.arm(true).end) - origin,
                left_foot - origin,
                right_foot - origin,
            ],
            com: model.com(&d) - feet_mid,
        }
    }
}

/// One reference frame.
#[derive(Debug, Clone, PartialEq)]
pub struct RefFrame {
    /// Joint angles, rad, model order.
    pub angles: Vec<f64>,
    /// Joint velocities to the next frame, rad/s.
    pub velocities: Vec<f64>,
    /// Torso pose.
    pub torso: Isometry3<f64>,
    /// Kinematic features.
    pub features: PoseFeatures,
}

/// A clip ready for training.
#[derive(Debug, Clone)]
pub struct Reference {
    /// Clip name.
    pub name: String,
    /// Whether the clip loops.
    pub looping: bool,
    /// Seconds per frame.
    pub dt: f64,
    /// Frames.
    pub frames: Vec<RefFrame>,
    /// Indices (model order) of the joints the clip moves.
    pub active: Vec<usize>,
    /// The robot model.
    pub model: NaoModel,
}

impl Reference {
    /// Builds the reference of a clip for its robot model.
    pub fn new(clip: &Clip, model: NaoModel) -> Reference {
        let angles = clip.model_angles(&model);
        let n = angles.len();
        let mut frames = Vec::with_capacity(n);
        for (i, (frame, a)) in clip.frames.iter().zip(&angles).enumerate() {
            let next = if i + 1 < n {
                &angles[i + 1]
            } else if clip.looping && n > 1 {
                &angles[0]
            } else {
                a
            };
            let velocities = a
                .iter()
                .zip(next)
                .map(|(q0, q1)| (q1 - q0) / clip.dt)
                .collect();
            let torso = frame.torso_iso(&model);
            frames.push(RefFrame {
                features: PoseFeatures::of(&model, &torso, a),
                angles: a.clone(),
                velocities,
                torso,
            });
        }
        let active = (0..model.joints.len())
            .filter(|&j| {
                let (lo, hi) = angles.iter().fold((f64::MAX, f64::MIN), |(lo, hi), a| {
                    (lo.min(a[j]), hi.max(a[j]))
                });
                (hi - lo).to_degrees() > ACTIVE_RANGE_DEG
            })
            .collect();
        Reference {
            name: clip.name.clone(),
            looping: clip.looping,
            dt: clip.dt,
            frames,
            active,
            model,
        }
    }

    /// Number of frames.
    pub fn len(&self) -> usize {
        self.frames.len()
    }

    /// Whether the clip has no frames.
    pub fn is_empty(&self) -> bool {
        self.frames.is_empty()
    }

    /// The frame at step `k` from start frame `start` (wrapping for looping clips, the last
    /// frame held otherwise).
    pub fn frame(&self, start: usize, k: usize) -> &RefFrame {
        let n = self.frames.len();
        let i = start + k;
        if self.looping {
            &self.frames[i % n]
        } else {
            &self.frames[i.min(n - 1)]
        }
    }

    /// Phase in [0, 1) of step `k` from `start`.
    pub fn phase(&self, start: usize, k: usize) -> f64 {
        let n = self.frames.len().max(1);
        let i = start + k;
        if self.looping {
            (i % n) as f64 / n as f64
        } else {
            (i.min(n - 1)) as f64 / n as f64
        }
    }

    /// The horizontal direction the clip's torso travels, from its first frame to its last (unit,
    /// z = 0); where it travels less than 5 cm, the first frame's facing.
    pub fn travel_direction(&self) -> Vector3<f64> {
        match (self.frames.first(), self.frames.last()) {
            (Some(a), Some(b)) => spark_motions::clip::travel_direction(&a.torso, &b.torso),
            _ => Vector3::y(),
        }
    }

    /// Joint perceptor names in model order.
    pub fn joint_names(&self) -> Vec<String> {
        self.model.joint_names()
    }

    /// The heading of a frame's torso: world yaw in degrees, 0 facing +y, counter-clockwise
    /// (the trainer's `move` convention).
    pub fn yaw_deg(&self, frame: usize) -> f64 {
        let fwd = self.frames[frame].torso.rotation * Vector3::y();
        (-fwd.x).atan2(fwd.y).to_degrees()
    }
}
