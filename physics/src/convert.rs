//! Conversions between the world's nalgebra `f64` types and parry's glam `f32` types, for the
//! collision queries that go to parry (robot against robot or goal post).

use nalgebra::{Isometry3, UnitQuaternion, Vector3};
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

/// nalgebra → glam pose.
pub(crate) fn pose_to_r(p: &Isometry3<f64>) -> Pose {
    Pose::from_parts(vec_to_r(&p.translation.vector), rot_to_r(&p.rotation))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn poses_cross_over() {
        let p = Isometry3::new(Vector3::new(0.5, -1.0, 0.385), Vector3::new(0.1, -0.2, 1.3));
        let r = pose_to_r(&p);
        assert!((vec_from_r(r.translation) - p.translation.vector).norm() < 1e-6);
        let x = vec_from_r(r.rotation * Vector::X);
        assert!((x - p.rotation * Vector3::x()).norm() < 1e-6);
    }
}
