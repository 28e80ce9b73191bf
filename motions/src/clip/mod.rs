//! The clip format the agent trains on (serde JSON).
//!
//! ```json
//! {
//!   "format": "spark-rs-clip", "version": 1,
//!   "name": "wave", "source": "cmu_141_16_wave_mb_reexport.bvh", "robot_type": 0, "looping": false,
//!   "dt": 0.02,
//!   "joints": ["hj1", "hj2", "raj1", ...],          // perceptor names, the order of every angle row
//!   "frames": [{
//!     "angles_deg": [0.0, -3.2, ...],                // one per joint, degrees, as the HJ perceptor reports
//!     "torso": {"position": [x, y, z], "orientation": [w, x, y, z]},   // world, floor z = 0, metres
//!     "contacts": {"left": true, "right": true},     // feet planted on the ground
//!     "effectors": {"head": [..], "left_hand": [..], "right_hand": [..], "left_foot": [..], "right_foot": [..]},
//!     "targets":   { ... same keys ... }             // retargeting targets (scaled source), if any
//!   }, ...]
//! }
//! ```
//!
//! Frames are 0.02 s apart (the server cycle). `torso`, `contacts`, `effectors` and `targets` are
//! optional (`null`) where unknown. Effector positions are world positions of the Nao's head
//! centre, hand tips (front of the lower arms) and ankles (the point of the lj6 axis under the lj5 axis) under the frame's torso pose.
//! The torso frame is the Nao's: x right, y forward, z up.

use std::path::Path;

use nalgebra::{Isometry3, Point3, Quaternion, Translation3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

use crate::error::MotionError;
use crate::nao::NaoModel;

/// The `format` tag.
pub const FORMAT: &str = "spark-rs-clip";
/// The current format version.
pub const VERSION: u32 = 1;
/// Seconds per frame: the server's cycle.
pub const DT: f64 = 0.02;

/// A motion clip in the Nao's joint space.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Clip {
    /// Always [`FORMAT`].
    pub format: String,
    /// Format version ([`VERSION`]).
    pub version: u32,
    /// Short name (`wave`, `squat`, file stem of the source).
    pub name: String,
    /// Source file or `handmade`.
    pub source: Option<String>,
    /// Robot type 0-4.
    pub robot_type: u8,
    /// Whether the last frame leads back into the first.
    pub looping: bool,
    /// Seconds per frame.
    pub dt: f64,
    /// Joint perceptor names, the order of `angles_deg`.
    pub joints: Vec<String>,
    /// The frames.
    pub frames: Vec<Frame>,
}

/// One frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Frame {
    /// Joint angles in degrees, clip joint order.
    pub angles_deg: Vec<f64>,
    /// Reference torso pose.
    pub torso: Option<TorsoPose>,
    /// Feet planted on the ground.
    pub contacts: Option<Contacts>,
    /// End-effector positions of the Nao in this frame.
    pub effectors: Option<Effectors>,
    /// Retargeting targets after scaling, for the quality report.
    pub targets: Option<Effectors>,
}

/// World torso pose.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TorsoPose {
    /// Torso centre (m).
    pub position: [f64; 3],
    /// Unit quaternion `[w, x, y, z]`.
    pub orientation: [f64; 4],
}

/// Foot contacts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Contacts {
    /// Left foot planted.
    pub left: bool,
    /// Right foot planted.
    pub right: bool,
}

/// End-effector positions (world, metres).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Effectors {
    /// Head centre.
    pub head: [f64; 3],
    /// Left hand tip.
    pub left_hand: [f64; 3],
    /// Right hand tip.
    pub right_hand: [f64; 3],
    /// Left ankle.
    pub left_foot: [f64; 3],
    /// Right ankle.
    pub right_foot: [f64; 3],
}

impl TorsoPose {
    /// From an isometry.
    pub fn from_iso(t: &Isometry3<f64>) -> TorsoPose {
        let q = t.rotation.quaternion();
        let p = t.translation.vector;
        TorsoPose {
            position: [p.x, p.y, p.z],
            orientation: [q.w, q.i, q.j, q.k],
        }
    }

    /// As an isometry (the quaternion is renormalised).
    pub fn iso(&self) -> Isometry3<f64> {
        let [w, x, y, z] = self.orientation;
        let q = UnitQuaternion::from_quaternion(Quaternion::new(w, x, y, z));
        let [px, py, pz] = self.position;
        Isometry3::from_parts(Translation3::new(px, py, pz), q)
    }
}

impl Effectors {
    /// Computes the effectors of the model under the given body deltas.
    pub fn of(model: &NaoModel, deltas: &[Isometry3<f64>]) -> Effectors {
        let p = |s| arr(model.site(deltas, s));
        Effectors {
            head: p(model.head()),
            left_hand: p(model.arm(false).end),
            right_hand: p(model.arm(true).end),
            left_foot: p(model.leg(false).end),
            right_foot: p(model.leg(true).end),
        }
    }

    /// The five points in order head, left hand, right hand, left foot, right foot.
    pub fn points(&self) -> [Point3<f64>; 5] {
        [
            self.head,
            self.left_hand,
            self.right_hand,
            self.left_foot,
            self.right_foot,
        ]
        .map(Point3::from)
    }
}

/// A point as an array.
pub fn arr(p: Point3<f64>) -> [f64; 3] {
    [p.x, p.y, p.z]
}

impl Frame {
    /// Angles in radians.
    pub fn angles_rad(&self) -> Vec<f64> {
        self.angles_deg.iter().map(|a| a.to_radians()).collect()
    }

    /// Torso pose, or the standing pose (torso `stand_height` above the origin) when unknown.
    pub fn torso_iso(&self, model: &NaoModel) -> Isometry3<f64> {
        self.torso
            .map(|t| t.iso())
            .unwrap_or_else(|| Isometry3::translation(0.0, 0.0, model.stand_height))
    }
}

impl Clip {
    /// An empty clip for a model.
    pub fn new(name: &str, source: Option<String>, model: &NaoModel, looping: bool) -> Clip {
        Clip {
            format: FORMAT.into(),
            version: VERSION,
            name: name.into(),
            source,
            robot_type: model.robot_type,
            looping,
            dt: DT,
            joints: model.joint_names(),
            frames: Vec::new(),
        }
    }

    /// Duration in seconds.
    pub fn duration(&self) -> f64 {
        self.frames.len().saturating_sub(1) as f64 * self.dt
    }

    /// Checks the format tag, version, dt and row lengths.
    pub fn validate(&self) -> Result<(), MotionError> {
        if self.format != FORMAT {
            return Err(MotionError::Clip(format!(
                "format is `{}`, expected `{FORMAT}`",
                self.format
            )));
        }
        if self.version != VERSION {
            return Err(MotionError::Clip(format!(
                "version {} is not supported",
                self.version
            )));
        }
        if self.dt.is_nan() || self.dt <= 0.0 {
            return Err(MotionError::Clip(format!(
                "dt {} must be positive",
                self.dt
            )));
        }
        if self.robot_type > 4 {
            return Err(MotionError::Clip(format!(
                "robot type {} is not 0-4",
                self.robot_type
            )));
        }
        for (i, f) in self.frames.iter().enumerate() {
            if f.angles_deg.len() != self.joints.len() {
                return Err(MotionError::Clip(format!(
                    "frame {i} has {} angles for {} joints",
                    f.angles_deg.len(),
                    self.joints.len()
                )));
            }
            if f.angles_deg.iter().any(|a| !a.is_finite()) {
                return Err(MotionError::Clip(format!(
                    "frame {i} has a non-finite angle"
                )));
            }
        }
        Ok(())
    }

    /// Parses and validates JSON.
    pub fn from_json(s: &str) -> Result<Clip, MotionError> {
        let c: Clip = serde_json::from_str(s)?;
        c.validate()?;
        Ok(c)
    }

    /// Pretty JSON.
    pub fn to_json(&self) -> Result<String, MotionError> {
        Ok(serde_json::to_string_pretty(self)?)
    }

    /// Reads a clip file.
    pub fn load(path: impl AsRef<Path>) -> Result<Clip, MotionError> {
        let s = std::fs::read_to_string(&path).map_err(|e| MotionError::io(&path, e))?;
        Self::from_json(&s)
    }

    /// Writes a clip file.
    pub fn save(&self, path: impl AsRef<Path>) -> Result<(), MotionError> {
        std::fs::write(&path, self.to_json()?).map_err(|e| MotionError::io(&path, e))
    }

    /// Angles (rad) of every frame, reordered to the model's joints (missing joints 0).
    pub fn model_angles(&self, model: &NaoModel) -> Vec<Vec<f64>> {
        let idx: Vec<Option<usize>> = model
            .joints
            .iter()
            .map(|j| self.joints.iter().position(|n| *n == j.name))
            .collect();
        self.frames
            .iter()
            .map(|f| {
                idx.iter()
                    .map(|i| {
                        i.and_then(|i| f.angles_deg.get(i))
                            .map_or(0.0, |a| a.to_radians())
                    })
                    .collect()
            })
            .collect()
    }

    /// Fills `effectors` of every frame from FK.
    pub fn fill_effectors(&mut self, model: &NaoModel) {
        let angles = self.model_angles(model);
        for (f, a) in self.frames.iter_mut().zip(&angles) {
            let d = model.deltas(&f.torso_iso(model), a);
            f.effectors = Some(Effectors::of(model, &d));
        }
    }
}

/// The horizontal direction (unit, z = 0) a torso travels from pose `first` to pose `last`; where
/// it travels less than 5 cm, the first pose's facing (its +y axis).
pub fn travel_direction(first: &Isometry3<f64>, last: &Isometry3<f64>) -> Vector3<f64> {
    let d = last.translation.vector - first.translation.vector;
    let travel = Vector3::new(d.x, d.y, 0.0);
    if travel.norm() > 0.05 {
        return travel.normalize();
    }
    let fwd = first.rotation * Vector3::y();
    Vector3::new(fwd.x, fwd.y, 0.0)
        .try_normalize(1e-9)
        .unwrap_or_else(Vector3::y)
}
