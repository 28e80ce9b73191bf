//! SimSpark's analytic self-collision test (§5.5): two of a robot's own box colliders
//! overlapping by more than a tolerance, excluding the pairs the model marks "no collide";
//! and the joint freeze the referee answers it with.
//!
//! Physics has no self-collision (each robot's colliders share one collision-group bit), so
//! this is a geometric query on the colliders' current poses, after a cheap bounding-box
//! test: a penetration deeper than the tolerance needs the boxes' world-axis bounds to
//! overlap by more than it on every axis.

use rapier3d::parry::query;
use rapier3d::prelude::*;

use super::{RobotId, World};

/// One box collider of a robot, as the self-collision rule needs it.
pub(crate) struct ScBox {
    pub(crate) handle: ColliderHandle,
    /// `setName` of the collider.
    pub(crate) name: Option<String>,
    /// Colliders it may overlap (`addNotCollideWithColliderName`).
    pub(crate) not_collide_with: Vec<String>,
    /// Joint effectors frozen when it collides (`addSCFreezeJointEffName`).
    pub(crate) freeze: Vec<String>,
}

impl ScBox {
    fn may_touch(&self, other: &ScBox) -> bool {
        let listed = |a: &ScBox, b: &ScBox| {
            b.name
                .as_ref()
                .is_some_and(|n| a.not_collide_with.iter().any(|x| x == n))
        };
        !listed(self, other) && !listed(other, self)
    }
}

impl World {
    /// The robot's self-collisions now: for every pair of its box colliders overlapping by
    /// more than `tolerance` metres (and not marked "no collide"), the joint effectors both
    /// boxes list for freezing. Empty for an unknown robot.
    pub fn self_collisions(&self, id: RobotId, tolerance: f64) -> Vec<Vec<String>> {
        let Some(robot) = self.robots.get(&id) else {
            return Vec::new();
        };
        let tol = tolerance as f32;
        // Poses from the bodies (a collider's own pose follows its body only at the next step).
        let boxes: Vec<(&ScBox, &Collider, Pose, Aabb)> = robot
            .sc_boxes
            .iter()
            .filter_map(|b| {
                let c = self.phys.colliders.get(b.handle)?;
                let pose =
                    *self.phys.bodies.get(c.parent()?)?.position() * *c.position_wrt_parent()?;
                Some((b, c, pose, c.shape().compute_aabb(&pose)))
            })
            .collect();
        let mut out = Vec::new();
        for (i, (a, ca, pa, ba)) in boxes.iter().enumerate() {
            for (b, cb, pb, bb) in &boxes[i + 1..] {
                let overlap = ba.maxs.min(bb.maxs) - ba.mins.max(bb.mins);
                if overlap.x <= tol || overlap.y <= tol || overlap.z <= tol || !a.may_touch(b) {
                    continue;
                }
                let deep = query::contact(pa, ca.shape(), pb, cb.shape(), 0.0)
                    .ok()
                    .flatten()
                    .is_some_and(|c| -c.dist > tol);
                if deep {
                    let mut names = a.freeze.clone();
                    names.extend(b.freeze.iter().filter(|n| !a.freeze.contains(n)).cloned());
                    out.push(names);
                }
            }
        }
        out
    }

    /// Freezes (or thaws) the joints of the named effectors: a frozen joint is held at zero
    /// velocity and its commands are ignored. Unknown names are skipped.
    pub fn freeze_joints(&mut self, id: RobotId, effectors: &[String], frozen: bool) {
        let Some(robot) = self.robots.get_mut(&id) else {
            return;
        };
        for j in &robot.joints {
            if !j
                .effector
                .as_ref()
                .is_some_and(|e| effectors.iter().any(|n| n == e))
            {
                continue;
            }
            for &d in &j.dofs {
                let dof = &mut robot.dofs[d];
                dof.frozen = frozen;
                if frozen {
                    dof.v_cmd = 0.0;
                }
            }
        }
    }
}
