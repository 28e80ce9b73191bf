//! Spark-RS motions: BVH motion capture, the Nao's kinematics, retargeting onto the Nao's hinge
//! joints, the clip format the agent trains on, hand-made clips, a quality report and pictures.
//!
//! * [`bvh`]: read and write BVH files ([`bvh::parse`], [`bvh::write`]).
//! * [`skeleton`]: BVH forward kinematics and normalisation to metres, Z up, floor at 0 ([`skeleton::Motion`]).
//! * [`nao`]: the Nao of any robot type 0-4 from spark-rsg, FK, centre of mass, DLS IK, BVH export.
//! * [`retarget`]: joint maps and the retargeting pipeline ([`retarget::retarget`]).
//! * [`clip`]: the JSON clip format ([`clip::Clip`]).
//! * [`handmade`]: wave, hands-opposite, squat and walk-in-place clips from keyframes.
//! * [`quality`]: the quality report of a clip ([`quality::QualityReport`]).
//! * [`render`]: contact sheet and joint-curve PNGs.

pub mod bvh;
pub mod clip;
pub mod error;
pub mod handmade;
pub mod nao;
pub mod quality;
pub mod render;
pub mod retarget;
pub mod skeleton;

pub use error::{BvhError, BvhErrorKind, MotionError};
