//! Read-only queries on a built robot (poses, joint state) and its removal.

use nalgebra::Isometry3;
use rapier3d::prelude::*;

use super::build::{Dof, Robot};
use super::convert::pose_from_r;

impl Robot {
    /// The torso's world pose.
    pub(crate) fn torso_pose(&self, phys: &PhysicsWorld) -> Isometry3<f64> {
        pose_from_r(phys.bodies[self.links[self.root].handle].position())
    }

    /// A body's world pose by part name.
    pub(crate) fn body_pose(&self, phys: &PhysicsWorld, part: &str) -> Option<Isometry3<f64>> {
        let l = self.links.iter().find(|l| l.name == part)?;
        Some(pose_from_r(phys.bodies[l.handle].position()))
    }

    /// Part names in model order (virtual links last).
    pub(crate) fn body_names(&self) -> Vec<String> {
        self.links.iter().map(|l| l.name.clone()).collect()
    }

    /// Lowest world z of any collider, from the bodies' current poses.
    pub(crate) fn lowest_point(&self, phys: &PhysicsWorld) -> f64 {
        let mut z = f64::INFINITY;
        for &h in &self.colliders {
            let Some(c) = phys.colliders.get(h) else {
                continue;
            };
            let (Some(parent), Some(local)) = (c.parent(), c.position_wrt_parent()) else {
                continue;
            };
            let pose = *phys.bodies[parent].position() * *local;
            z = z.min(c.shape().compute_aabb(&pose).mins.z as f64);
        }
        z
    }

    /// Current angle and rate of a DoF (rad, rad/s).
    pub(crate) fn dof_state(phys: &PhysicsWorld, dof: &Dof) -> (f64, f64) {
        let Some(id) = phys.multibody_joints.rigid_body_link(dof.child) else {
            return (0.0, 0.0);
        };
        let Some(mb) = phys.multibody_joints.get_multibody(id.multibody) else {
            return (0.0, 0.0);
        };
        let Some(link) = mb.link(id.id) else {
            return (0.0, 0.0);
        };
        let q = link.joint().coords()[3] as f64;
        let qd = mb.joint_velocity(link).get(0).copied().unwrap_or(0.0) as f64;
        (q, qd)
    }

    /// Removes every body (with its colliders and joints).
    pub(crate) fn remove_from(self, phys: &mut PhysicsWorld) {
        for l in self.links.iter().rev() {
            phys.bodies.remove(
                l.handle,
                &mut phys.islands,
                &mut phys.colliders,
                &mut phys.impulse_joints,
                &mut phys.multibody_joints,
                &mut phys.soft_bodies,
                true,
            );
        }
    }
}
