//! A rigid body as ODE keeps one: centre of mass at the body origin, orientation as a unit
//! quaternion and its rotation matrix, linear and angular velocity in the world frame, and the
//! force and torque accumulated for the next step.

use nalgebra::{Isometry3, Matrix3, Quaternion, Translation3, UnitQuaternion, Vector3};

/// Mass properties: total mass and the inertia tensor about the centre of mass in the body
/// frame (ODE's `dMass` with the centre at the origin).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MassProps {
    /// Mass, kg (positive).
    pub mass: f64,
    /// Inertia about the centre of mass, body frame, kg·m².
    pub inertia: Matrix3<f64>,
}

impl MassProps {
    /// Principal moments of inertia (a diagonal tensor).
    pub fn diagonal(mass: f64, moments: Vector3<f64>) -> MassProps {
        MassProps {
            mass,
            inertia: Matrix3::from_diagonal(&moments),
        }
    }
}

/// One rigid body.
#[derive(Debug, Clone)]
pub struct Body {
    /// Centre of mass, world frame.
    pub pos: Vector3<f64>,
    /// Orientation (w, x, y, z), kept normalised as ODE does after each step.
    pub q: [f64; 4],
    /// The rotation matrix of `q` (body → world).
    pub rot: Matrix3<f64>,
    /// Linear velocity of the centre of mass, world frame.
    pub lin_vel: Vector3<f64>,
    /// Angular velocity, world frame.
    pub ang_vel: Vector3<f64>,
    /// Mass properties.
    pub mass: MassProps,
    /// `1 / mass`.
    pub inv_mass: f64,
    /// Inverse inertia, body frame.
    pub inv_inertia: Matrix3<f64>,
    /// Force accumulated for the next step, world frame (cleared by the step).
    pub force: Vector3<f64>,
    /// Torque accumulated for the next step, world frame (cleared by the step).
    pub torque: Vector3<f64>,
    /// Whether gravity acts on the body.
    pub gravity: bool,
    /// Whether the body takes part in steps (ODE's enabled flag; auto-disable clears it).
    pub enabled: bool,
    /// Steps the body has spent below the auto-disable thresholds.
    pub(crate) idle_steps: u32,
}

impl Body {
    /// A body at rest with pose `pose`. `None` if the mass or inertia is not positive and
    /// finite.
    pub fn new(pose: &Isometry3<f64>, mass: MassProps) -> Option<Body> {
        let inv_inertia = mass.inertia.try_inverse()?;
        let ok = mass.mass.is_finite()
            && mass.mass > 0.0
            && mass.inertia.iter().all(|v| v.is_finite())
            && (0..3).all(|i| mass.inertia[(i, i)] > 0.0);
        if !ok {
            return None;
        }
        let mut b = Body {
            pos: Vector3::zeros(),
            q: [1.0, 0.0, 0.0, 0.0],
            rot: Matrix3::identity(),
            lin_vel: Vector3::zeros(),
            ang_vel: Vector3::zeros(),
            mass,
            inv_mass: 1.0 / mass.mass,
            inv_inertia,
            force: Vector3::zeros(),
            torque: Vector3::zeros(),
            gravity: true,
            enabled: true,
            idle_steps: 0,
        };
        b.set_pose(pose);
        Some(b)
    }

    /// The body's pose.
    pub fn pose(&self) -> Isometry3<f64> {
        let q = Quaternion::new(self.q[0], self.q[1], self.q[2], self.q[3]);
        Isometry3::from_parts(
            Translation3::from(self.pos),
            UnitQuaternion::new_unchecked(q),
        )
    }

    /// Moves the body (velocities are kept; callers zero them where SimSpark does).
    pub fn set_pose(&mut self, pose: &Isometry3<f64>) {
        self.pos = pose.translation.vector;
        let q = pose.rotation.quaternion();
        self.q = [q.w, q.i, q.j, q.k];
        normalize4(&mut self.q);
        self.rot = q_to_r(&self.q);
    }

    /// Sets both velocities to zero.
    pub fn stop(&mut self) {
        self.lin_vel = Vector3::zeros();
        self.ang_vel = Vector3::zeros();
    }

    /// The inertia tensor in the world frame, `R I Rᵀ`.
    pub fn world_inertia(&self) -> Matrix3<f64> {
        self.rot * self.mass.inertia * self.rot.transpose()
    }

    /// The inverse inertia in the world frame, `R I⁻¹ Rᵀ`.
    pub fn world_inv_inertia(&self) -> Matrix3<f64> {
        self.rot * self.inv_inertia * self.rot.transpose()
    }

    /// A point given in the body frame, in the world frame.
    pub fn to_world(&self, local: &Vector3<f64>) -> Vector3<f64> {
        self.pos + self.rot * local
    }

    /// Velocity of the body's material point at world position `p`.
    pub fn point_velocity(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.lin_vel + self.ang_vel.cross(&(p - self.pos))
    }

    /// ODE's `dxStepBody` without its optional features: position by the new linear velocity,
    /// orientation by the infinitesimal rotation `q += h · ½ (0, ω) q`, then normalised.
    pub fn integrate(&mut self, h: f64) {
        self.pos += self.lin_vel * h;
        let w = &self.ang_vel;
        let q = self.q;
        // dDQfromW: dq = ½ (0, ω) ⊗ q with ω in the world frame.
        let dq = [
            0.5 * (-w.x * q[1] - w.y * q[2] - w.z * q[3]),
            0.5 * (w.x * q[0] + w.y * q[3] - w.z * q[2]),
            0.5 * (-w.x * q[3] + w.y * q[0] + w.z * q[1]),
            0.5 * (w.x * q[2] - w.y * q[1] + w.z * q[0]),
        ];
        for (qi, d) in self.q.iter_mut().zip(dq) {
            *qi += h * d;
        }
        normalize4(&mut self.q);
        self.rot = q_to_r(&self.q);
    }
}

/// ODE's `dNormalize4` (a zero quaternion becomes the identity).
pub(crate) fn normalize4(q: &mut [f64; 4]) {
    let l = q.iter().map(|v| v * v).sum::<f64>();
    if l > 0.0 && l.is_finite() {
        let k = 1.0 / l.sqrt();
        for v in q.iter_mut() {
            *v *= k;
        }
    } else {
        *q = [1.0, 0.0, 0.0, 0.0];
    }
}

/// ODE's `dQtoR`: the rotation matrix of a unit quaternion (w, x, y, z).
pub(crate) fn q_to_r(q: &[f64; 4]) -> Matrix3<f64> {
    let (qq1, qq2, qq3) = (2.0 * q[1] * q[1], 2.0 * q[2] * q[2], 2.0 * q[3] * q[3]);
    Matrix3::new(
        1.0 - qq2 - qq3,
        2.0 * (q[1] * q[2] - q[0] * q[3]),
        2.0 * (q[1] * q[3] + q[0] * q[2]),
        2.0 * (q[1] * q[2] + q[0] * q[3]),
        1.0 - qq1 - qq3,
        2.0 * (q[2] * q[3] - q[0] * q[1]),
        2.0 * (q[1] * q[3] - q[0] * q[2]),
        2.0 * (q[2] * q[3] + q[0] * q[1]),
        1.0 - qq1 - qq2,
    )
}

/// Quaternion product `a ⊗ b` (w, x, y, z).
pub(crate) fn q_mul(a: &[f64; 4], b: &[f64; 4]) -> [f64; 4] {
    [
        a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
        a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
        a[0] * b[2] + a[2] * b[0] + a[3] * b[1] - a[1] * b[3],
        a[0] * b[3] + a[3] * b[0] + a[1] * b[2] - a[2] * b[1],
    ]
}

/// The conjugate (inverse of a unit quaternion).
pub(crate) fn q_conj(a: &[f64; 4]) -> [f64; 4] {
    [a[0], -a[1], -a[2], -a[3]]
}

/// ODE's `dPlaneSpace`: two unit vectors completing `n` (unit) to an orthonormal basis.
pub(crate) fn plane_space(n: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    if n.z.abs() > std::f64::consts::FRAC_1_SQRT_2 {
        let a = n.y * n.y + n.z * n.z;
        let k = 1.0 / a.sqrt();
        let p = Vector3::new(0.0, -n.z * k, n.y * k);
        let q = Vector3::new(a * k, -n.x * p.z, n.x * p.y);
        (p, q)
    } else {
        let a = n.x * n.x + n.y * n.y;
        let k = 1.0 / a.sqrt();
        let p = Vector3::new(-n.y * k, n.x * k, 0.0);
        let q = Vector3::new(-n.z * p.y, n.z * p.x, a * k);
        (p, q)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn q_to_r_matches_nalgebra() {
        let u = UnitQuaternion::from_euler_angles(0.3, -1.1, 2.0);
        let q = [u.w, u.i, u.j, u.k];
        let r = q_to_r(&q);
        assert!((r - u.to_rotation_matrix().into_inner()).norm() < 1e-12);
        let p = q_mul(&q, &q_conj(&q));
        assert!((p[0] - 1.0).abs() < 1e-12 && p[1..].iter().all(|v| v.abs() < 1e-12));
    }

    #[test]
    fn plane_space_is_orthonormal() {
        for n in [
            Vector3::z(),
            -Vector3::x(),
            Vector3::new(1.0, 2.0, -0.5).normalize(),
        ] {
            let (p, q) = plane_space(&n);
            for (a, b) in [(p, q), (p, n), (q, n)] {
                assert!(a.dot(&b).abs() < 1e-12);
            }
            assert!((p.norm() - 1.0).abs() < 1e-12 && (q.norm() - 1.0).abs() < 1e-12);
            assert!((n.cross(&p) - q).norm() < 1e-12, "q = n x p");
        }
    }

    #[test]
    fn integration_turns_about_the_world_axis() {
        let mut b = Body::new(
            &Isometry3::identity(),
            MassProps::diagonal(1.0, Vector3::repeat(0.1)),
        )
        .unwrap();
        b.ang_vel = Vector3::new(0.0, 0.0, 1.0);
        b.lin_vel = Vector3::new(1.0, 0.0, 0.0);
        for _ in 0..100 {
            b.integrate(0.01);
        }
        let yaw = b.pose().rotation.euler_angles().2;
        assert!((yaw - 1.0).abs() < 1e-3, "{yaw}");
        assert!((b.pos.x - 1.0).abs() < 1e-12);
        assert!(
            Body::new(
                &Isometry3::identity(),
                MassProps::diagonal(0.0, Vector3::repeat(1.0))
            )
            .is_none()
        );
    }
}
