//! SimSpark's analytic self-collision test (§5.5): two of a robot's own box colliders
//! overlapping by more than a tolerance, excluding the pairs the model marks "no collide";
//! and the joint freeze the referee answers it with.
//!
//! Physics has no self-collision (a robot's parts are never paired), so this is a geometric
//! query on the colliders' current poses, after a cheap bounding-box test: a penetration
//! deeper than the tolerance needs the boxes' world-axis bounds to overlap by more than it on
//! every axis.

use super::robot::RobotCollider;
use super::{RobotId, World};
use spark_physics::collide::{self, Geom};

fn may_touch(a: &RobotCollider, b: &RobotCollider) -> bool {
    let listed = |x: &RobotCollider, y: &RobotCollider| {
        y.name
            .as_ref()
            .is_some_and(|n| x.not_collide_with.iter().any(|c| c == n))
    };
    !listed(a, b) && !listed(b, a)
}

impl World {
    /// The robot's self-collisions now: for every pair of its box colliders overlapping by
    /// more than `tolerance` metres (and not marked "no collide"), the joint effectors both
    /// boxes list for freezing. Empty for an unknown robot.
    pub fn self_collisions(&self, id: RobotId, tolerance: f64) -> Vec<Vec<String>> {
        let Some(robot) = self.robots.get(&id) else {
            return Vec::new();
        };
        let boxes: Vec<_> = robot
            .colliders
            .iter()
            .filter(|c| matches!(c.geom, Geom::Box(_)))
            .map(|c| {
                let p = robot.placed(&self.dynamics, c);
                (c, p, p.aabb())
            })
            .collect();
        let mut out = Vec::new();
        let mut pts = Vec::new();
        for (i, (a, pa, ba)) in boxes.iter().enumerate() {
            for (b, pb, bb) in &boxes[i + 1..] {
                let overlap = ba.1.inf(&bb.1) - ba.0.sup(&bb.0);
                if overlap.x <= tolerance
                    || overlap.y <= tolerance
                    || overlap.z <= tolerance
                    || !may_touch(a, b)
                {
                    continue;
                }
                pts.clear();
                collide::generic(pa, pb, &mut pts);
                if pts.iter().any(|p| p.depth > tolerance) {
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
                    super::motor::set_velocity(&mut self.dynamics, dof.joint, dof.axis, 0.0);
                }
            }
        }
    }
}
