//! SimSpark's analytic self-collision test (§5.5): two of a robot's own box colliders
//! overlapping by more than a tolerance, excluding the pairs the model marks "no collide";
//! and the joint freeze the referee answers it with.
//!
//! Physics has no self-collision (a robot's parts are never paired), so this is a geometric
//! query on the colliders' current poses, with SimSpark's own separating-axis test and its
//! quirks (found in the SimSpark source; the rule and the numbers decide whether a walk that
//! crosses its legs is frozen, so they are copied, not approximated).

use nalgebra::{Matrix3, Vector3};
use spark_physics::collide::Geom;

use super::robot::RobotCollider;
use super::{RobotId, World};

/// A box's orientation and half extents, in `float` as SimSpark's test has them.
type Box32 = (Matrix3<f32>, Vector3<f32>);

/// SimSpark's `BoxCollider::CheckSeparatingPlane`: whether `axis` separates the two boxes by
/// more than `-tol` (`|d·L| + tol > r₁ + r₂`, in `float`). The axis is not normalised.
fn separates(
    d: &Vector3<f32>,
    axis: &Vector3<f32>,
    (ra, ha): (&Matrix3<f32>, &Vector3<f32>),
    (rb, hb): (&Matrix3<f32>, &Vector3<f32>),
    tol: f32,
) -> bool {
    let r = |rot: &Matrix3<f32>, h: &Vector3<f32>| -> f32 {
        (0..3).map(|i| (rot.column(i) * h[i]).dot(axis).abs()).sum()
    };
    d.dot(axis).abs() + tol > r(ra, ha) + r(rb, hb)
}

/// SimSpark's `BoxCollider::CheckCollisions`: no separating axis among the 15 of two oriented
/// boxes, each box counting `tol` thinner. The nine edge axes are cross products left
/// unnormalised, as SimSpark leaves them: for nearly parallel edges such an axis is short and
/// `tol` alone separates, so boxes with a parallel pair of axes (parts related by one hinge)
/// never collide.
fn boxes_collide(
    a: (&Vector3<f32>, &Matrix3<f32>, &Vector3<f32>),
    b: (&Vector3<f32>, &Matrix3<f32>, &Vector3<f32>),
    tol: f32,
) -> bool {
    let d = b.0 - a.0;
    let (ea, eb) = ((a.1, a.2), (b.1, b.2));
    let mut axes: Vec<Vector3<f32>> = Vec::with_capacity(15);
    for i in 0..3 {
        axes.push(a.1.column(i).into_owned());
    }
    for i in 0..3 {
        axes.push(b.1.column(i).into_owned());
    }
    for i in 0..3 {
        for j in 0..3 {
            axes.push(a.1.column(i).cross(&b.1.column(j)));
        }
    }
    !axes.iter().any(|ax| separates(&d, ax, ea, eb, tol))
}

impl World {
    /// The robot's self-collisions now (SimSpark's `AnalyseSelfCollisionFouls`): every pair
    /// of its box colliders, in model order, that SimSpark's separating-axis test finds
    /// overlapping by more than `tolerance` metres, except where the later box lists the
    /// earlier one as "no collide"; for each, the joint effectors both boxes list for
    /// freezing. Empty for an unknown robot.
    pub fn self_collisions(&self, id: RobotId, tolerance: f64) -> Vec<Vec<String>> {
        let Some(robot) = self.robots.get(&id) else {
            return Vec::new();
        };
        let boxes: Vec<(&RobotCollider, Vector3<f32>, Box32)> = robot
            .colliders
            .iter()
            .filter_map(|c| {
                let Geom::Box(side) = c.geom else {
                    return None;
                };
                let p = robot.placed(&self.dynamics, c);
                Some((
                    c,
                    p.pos.map(|v| v as f32),
                    (p.rot.map(|v| v as f32), side.map(|v| (v * 0.5) as f32)),
                ))
            })
            .collect();
        let tol = tolerance as f32;
        let mut out = Vec::new();
        for (i, (a, pa, (ra, ha))) in boxes.iter().enumerate() {
            for (b, pb, (rb, hb)) in &boxes[i + 1..] {
                let excluded = a
                    .name
                    .as_ref()
                    .is_some_and(|n| b.not_collide_with.iter().any(|x| x == n));
                if excluded || !boxes_collide((pa, ra, ha), (pb, rb, hb), tol) {
                    continue;
                }
                let mut names = a.freeze.clone();
                names.extend(b.freeze.iter().filter(|n| !a.freeze.contains(n)).cloned());
                out.push(names);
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
                // A frozen effector writes 0 at its next command; until then the motor keeps
                // its velocity, as SimSpark's disabled hinge effector does.
                dof.frozen = frozen;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rot(axis: Vector3<f32>, angle: f32) -> Matrix3<f32> {
        nalgebra::Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(axis), angle)
            .into_inner()
    }

    #[test]
    fn simsparks_box_test_counts_tolerance_and_ignores_parallel_boxes() {
        let h = Vector3::new(0.05, 0.05, 0.05);
        let (ra, pa) = (rot(Vector3::new(1.0, 2.0, 3.0), 0.7), Vector3::zeros());
        let rb = rot(Vector3::new(-2.0, 1.0, 0.5), 1.1);
        // Deep overlap of two boxes turned against each other: a collision.
        let pb = Vector3::new(0.02, 0.0, 0.0);
        assert!(boxes_collide((&pa, &ra, &h), (&pb, &rb, &h), 0.04));
        // Apart by more than the boxes' reach: none.
        let far = Vector3::new(0.3, 0.0, 0.0);
        assert!(!boxes_collide((&pa, &ra, &h), (&far, &rb, &h), 0.04));
        // The same overlap with every axis parallel (one box turned about another's axis
        // only): SimSpark's unnormalised edge axes separate it.
        let rc = ra * rot(Vector3::z(), 0.3);
        assert!(!boxes_collide((&pa, &ra, &h), (&pb, &rc, &h), 0.04));
        // Without the tolerance a slight overlap counts; with it, not.
        let touch = Vector3::new(0.0, 0.0, 0.0);
        let tiny = Vector3::new(0.0095, 0.0095, 0.0095);
        let near = ra * Vector3::new(0.059, 0.0, 0.0);
        assert!(boxes_collide((&touch, &ra, &h), (&near, &rb, &tiny), 0.0));
        assert!(!boxes_collide((&touch, &ra, &h), (&near, &rb, &tiny), 0.04));
    }
}
