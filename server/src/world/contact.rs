//! Contacts: SimSpark's surface parameters mapped onto rapier, collision groups (no
//! self-collision) and the force resistance perceptors' readout.
//!
//! # What differs from SimSpark (§4.5)
//!
//! * **Friction**: ODE uses μ = ∞ for robot parts (and the field), mixed by averaging, so feet
//!   never slide; rapier needs a finite Coulomb coefficient: [`ContactConfig::friction`] = 1000
//!   bounds the friction impulse far above anything a 4.6 kg robot can load it with. ODE's
//!   force-dependent slip (5e−3 m/s/N) has no rapier counterpart and is absent: feet creep
//!   slightly less than in SimSpark under tangential load.
//! * **Softness**: ODE's contact for robot–field mixes soft ERP (0.6 + 0.2)/2 = 0.4 with the
//!   robot's soft CFM 1e−4 (the field's CFM mode is off). As a spring per contact point that is
//!   k = ERP/(CFM·dt) = 2e5 N/m and c = (1 − ERP)/CFM = 6e3 N·s/m. rapier expresses softness
//!   mass-normalised (natural frequency, damping ratio); with a standing Nao's share of about
//!   0.58 kg per contact point (4.6 kg on 8 points) that is f = √(k/m)/2π ≈ 93 Hz and
//!   ζ = c/(2√(k·m)) ≈ 8.8. Robot–robot contacts (ERP 0.6, CFM 1e−4) come out within 20 % of
//!   that, so one setting serves both.
//! * **Surface layer**: ODE's 0.001 m becomes rapier's allowed linear error.
//! * **Bounce** is off for robot parts in SimSpark; restitution 0 here.
//! * **Contact count**: ODE keeps at most 4 contacts per geom pair; rapier's box–plane manifold
//!   has 4 points too.
//! * **Self-collision** is off in SimSpark's physics: every robot gets one collision-group bit
//!   and does not collide with its own bit.

use nalgebra::{Isometry3, UnitQuaternion, Vector3};
use rapier3d::prelude::*;
use rapier3d::utils::OrthonormalBasis;
use spark_rsg::robot::Shape;

use super::convert::{pose_from_r, vec_from_r};
use super::robot::Robot;

/// Contact parameters (see the module documentation for how they derive from SimSpark's).
#[derive(Debug, Clone, PartialEq)]
pub struct ContactConfig {
    /// Coulomb friction coefficient of every robot and ground collider (ODE: ∞).
    pub friction: f64,
    /// Contact softness: natural frequency, Hz.
    pub frequency: f64,
    /// Contact softness: damping ratio.
    pub damping_ratio: f64,
    /// Penetration the solver leaves uncorrected, m (ODE's surface layer).
    pub allowed_penetration: f64,
}

impl Default for ContactConfig {
    fn default() -> Self {
        ContactConfig {
            friction: 1000.0,
            frequency: 93.0,
            damping_ratio: 8.8,
            allowed_penetration: 0.001,
        }
    }
}

impl ContactConfig {
    /// Writes the solver-side settings into rapier's parameters.
    pub(crate) fn apply(&self, p: &mut IntegrationParameters) {
        let soft = SpringCoefficients::new(self.frequency as f32, self.damping_ratio as f32);
        p.contact_softness = soft;
        p.static_contact_softness = soft;
        p.normalized_allowed_linear_error = self.allowed_penetration as f32;
    }
}

/// Collision groups of a robot with group bit `bit`: touches the ground and other robots,
/// not itself.
pub(crate) fn robot_groups(bit: u32) -> InteractionGroups {
    let me = Group::from_bits_truncate(1 << bit);
    InteractionGroups::new(me, Group::ALL ^ me, InteractionTestMode::And)
}

/// The field plane z = 0 (a fixed half-space).
pub(crate) fn add_ground(phys: &mut PhysicsWorld, cfg: &ContactConfig) {
    let ground = phys.bodies.insert(RigidBodyBuilder::fixed().build());
    let collider = ColliderBuilder::new(SharedShape::halfspace(Vector::Z))
        .friction(cfg.friction as f32)
        .restitution(0.0)
        .collision_groups(InteractionGroups::new(
            Group::GROUP_1,
            Group::ALL,
            InteractionTestMode::And,
        ));
    phys.colliders
        .insert_with_parent(collider, ground, &mut phys.bodies);
}

/// rapier geometry for a model shape (planes are not robot geometry).
pub(crate) fn shape(s: &Shape) -> Option<SharedShape> {
    let h = |v: f64| (v * 0.5) as f32;
    Some(match *s {
        Shape::Box { size } => SharedShape::cuboid(h(size.x), h(size.y), h(size.z)),
        Shape::Sphere { radius } => SharedShape::ball(radius as f32),
        Shape::Capsule { radius, length } => SharedShape::capsule_z(h(length), radius as f32),
        Shape::Cylinder { radius, length } => SharedShape::cylinder(h(length), radius as f32),
        Shape::Plane { .. } => return None,
    })
}

/// The frame of the rapier shape relative to the model's: rapier cylinders run along y, ODE's
/// along z.
pub(crate) fn shape_frame(s: &Shape) -> Isometry3<f64> {
    match s {
        Shape::Cylinder { .. } => Isometry3::from_parts(
            Default::default(),
            UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_2),
        ),
        _ => Isometry3::identity(),
    }
}

/// A massless robot collider (the body carries the model's mass properties).
pub(crate) fn robot_collider(
    shape: SharedShape,
    local: Pose,
    groups: InteractionGroups,
    friction: f64,
) -> Collider {
    ColliderBuilder::new(shape)
        .position(local)
        .density(0.0)
        .friction(friction as f32)
        .restitution(0.0)
        .collision_groups(groups)
        .build()
}

/// Adds the contact forces of the last rapier step to each FRP's sums.
///
/// The solver stores per contact the normal impulse summed over its sub-iterations and the
/// tangent impulse in a basis it derives deterministically from the normal (reproduced here),
/// both applied to the pair's first collider; force = impulse / step length.
pub(crate) fn accumulate_frp(phys: &PhysicsWorld, robot: &mut Robot, dt: f64) {
    for frp in &mut robot.frps {
        for &h in &frp.colliders {
            for pair in phys.narrow_phase.contact_pairs_with(h) {
                let sign = if pair.collider1 == h { 1.0 } else { -1.0 };
                for m in pair.solver_manifolds() {
                    let dir1 = -m.data.normal;
                    let t1 = dir1.orthonormal_vector();
                    let t2 = dir1.cross(t1);
                    for sc in &m.data.solver_contacts {
                        let cid = sc.contact_indices()[0] as usize;
                        let Some(pt) = m.points.get(cid) else {
                            continue;
                        };
                        let imp = pt.data.impulse as f64;
                        if imp.is_nan() || imp <= 0.0 {
                            continue;
                        }
                        let ti = pt.data.tangent_impulse;
                        let j = dir1 * pt.data.impulse + t1 * ti.x + t2 * ti.y;
                        let f = vec_from_r(j) * (sign / dt);
                        let (p1, p2) = m.data.solver_contact_world_points(sc, &phys.bodies);
                        let p = vec_from_r((p1 + p2) * 0.5);
                        let w = imp / dt;
                        frp.f_sum += f;
                        frp.p_sum += p * w;
                        frp.w_sum += w;
                    }
                }
            }
        }
    }
}

/// Turns the cycle's sums into the reported FRP values (foot frame), SimSpark-style: no contact
/// → omitted; contact → force-weighted mean point and mean force over the substeps.
pub(crate) fn finish_frp(phys: &PhysicsWorld, robot: &mut Robot, substeps: usize) {
    for frp in &mut robot.frps {
        frp.present = frp.w_sum > 0.0;
        if frp.present {
            let pose = pose_from_r(phys.bodies[robot.links[frp.link].handle].position());
            let point = pose.inverse_transform_point(&(frp.p_sum / frp.w_sum).into());
            let force = pose.inverse_transform_vector(&(frp.f_sum / substeps as f64));
            frp.point = [point.x, point.y, point.z];
            frp.force = [force.x, force.y, force.z];
        }
        frp.f_sum = Vector3::zeros();
        frp.p_sum = Vector3::zeros();
        frp.w_sum = 0.0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn robots_touch_the_ground_and_each_other_but_not_themselves() {
        let ground = InteractionGroups::new(Group::GROUP_1, Group::ALL, InteractionTestMode::And);
        let (a, b) = (robot_groups(1), robot_groups(2));
        assert!(a.test(ground) && b.test(ground));
        assert!(a.test(b));
        assert!(!a.test(a));
    }

    #[test]
    fn softness_matches_the_ode_spring() {
        // k = ERP/(CFM dt), c = (1-ERP)/CFM for the mixed robot/field contact, per 0.58 kg.
        let (erp, cfm, dt, m): (f64, f64, f64, f64) = (0.4, 1e-4, 0.02, 4.607 / 8.0);
        let (k, c) = (erp / (cfm * dt), (1.0 - erp) / cfm);
        let f = (k / m).sqrt() / (2.0 * std::f64::consts::PI);
        let zeta = c / (2.0 * (k * m).sqrt());
        let cfg = ContactConfig::default();
        assert!((cfg.frequency - f).abs() < 1.0, "{f}");
        assert!((cfg.damping_ratio - zeta).abs() < 0.1, "{zeta}");
    }
}
