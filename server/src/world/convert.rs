//! Conversions between the API's nalgebra `f64` types and rapier's glam `f32` types.
//!
//! The world's public surface is `f64` (as the protocol and the model are); rapier3d is the
//! `f32` build, so every crossing goes through these few functions.

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};
use rapier3d::math::{Pose, Rotation, Vector};

/// nalgebra → glam vector.
pub(crate) fn vec_to_r(v: &Vector3<f64>) -> Vector {
    Vector::new(v.x as f32, v.y as f32, v.z as f32)
}

/// glam → nalgebra vector.
pub(crate) fn vec_from_r(v: Vector) -> Vector3<f64> {
    Vector3::new(v.x as f64, v.y as f64, v.z as f64)
}

/// nalgebra → glam rotation.
pub(crate) fn rot_to_r(q: &UnitQuaternion<f64>) -> Rotation {
    let c = q.coords;
    Rotation::from_xyzw(c.x as f32, c.y as f32, c.z as f32, c.w as f32).normalize()
}

/// glam → nalgebra rotation.
pub(crate) fn rot_from_r(q: Rotation) -> UnitQuaternion<f64> {
    UnitQuaternion::from_quaternion(Quaternion::new(
        q.w as f64, q.x as f64, q.y as f64, q.z as f64,
    ))
}

/// nalgebra → glam pose.
pub(crate) fn pose_to_r(p: &Isometry3<f64>) -> Pose {
    Pose::from_parts(vec_to_r(&p.translation.vector), rot_to_r(&p.rotation))
}

/// glam → nalgebra pose.
pub(crate) fn pose_from_r(p: &Pose) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::from(vec_from_r(p.translation)),
        rot_from_r(p.rotation),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn poses_round_trip() {
        let p = Isometry3::new(Vector3::new(0.5, -1.0, 0.385), Vector3::new(0.1, -0.2, 1.3));
        let back = pose_from_r(&pose_to_r(&p));
        assert!((back.translation.vector - p.translation.vector).norm() < 1e-6);
        assert!(back.rotation.angle_to(&p.rotation) < 1e-6);
    }
}
