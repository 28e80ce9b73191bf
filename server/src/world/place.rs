//! Placement: spawn, beam/init, trainer moves and the joint-angle training extension.
//!
//! SimSpark builds the robot in the air and `init`/`beam` put the torso at z = 0.4 whatever the
//! leg length (quirks 10-11: free fall, or feet inside the ground for types 1 and 3). Here every
//! placement is exact: the robot's lowest collider point is put at z = 0 and all velocities are
//! zeroed, so a standing robot starts at rest.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use rapier3d::prelude::*;

use super::WorldError;
use super::convert::{pose_from_r, pose_to_r};
use super::robot::{Kind, Robot};

/// Upright torso pose at `pos` with yaw `yaw_deg` about world z (0 = the model's orientation,
/// whose forward axis, local +y, is world +y).
pub(crate) fn upright(robot: &Robot, pos: Vector3<f64>, yaw_deg: f64) -> Isometry3<f64> {
    let yaw = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw_deg.to_radians());
    Isometry3::from_parts(Translation3::from(pos), yaw * robot.root_rot0)
}

/// Moves the whole robot rigidly so its torso has `pose`, keeping joint angles, zeroing every
/// velocity.
pub(crate) fn set_root_pose(phys: &mut PhysicsWorld, robot: &mut Robot, pose: Isometry3<f64>) {
    let root = robot.links[robot.root].handle;
    if let Some(rb) = phys.bodies.get_mut(root) {
        rb.set_position(pose_to_r(&pose), true);
    }
    refresh(phys, robot);
}

/// Zeroes velocities and recomputes every link pose from the root pose and joint coordinates
/// (a limb's root from the body it is welded to), so poses read back at once (not only after
/// the next step).
fn refresh(phys: &mut PhysicsWorld, robot: &mut Robot) {
    for link in &robot.links {
        if let Some(rb) = phys.bodies.get_mut(link.handle) {
            rb.set_linvel(Vector::ZERO, true);
            rb.set_angvel(Vector::ZERO, true);
        }
    }
    for tree in &robot.trees {
        let root = robot.links[tree.root].handle;
        if let Some((parent, weld)) = tree.weld {
            // Trees come parent first, so the parent's pose is already final.
            let pose = pose_from_r(phys.bodies[parent].position()) * weld;
            if let Some(rb) = phys.bodies.get_mut(root) {
                rb.set_position(pose_to_r(&pose), true);
            }
        }
        forward_kinematics(phys, root);
    }
    robot.reset_history();
}

/// Poses of every link of the multibody rooted at `root` from the root's pose.
fn forward_kinematics(phys: &mut PhysicsWorld, root: RigidBodyHandle) {
    if let Some(id) = phys
        .multibody_joints
        .rigid_body_link(root)
        .map(|l| l.multibody)
        && let Some(mb) = phys.multibody_joints.get_multibody_mut(id)
    {
        mb.generalized_velocity_mut().fill(0.0);
        mb.forward_kinematics(&phys.bodies, true);
        // Not `update_rigid_bodies`: it writes the link poses without flagging a position
        // change, so rapier would leave every non-root collider where it was until the end of
        // the next step, and that step's contacts (foot on the ground at the old spot, metres
        // away) would push the moved robot through lever arms of that length: the first-cycle
        // tip of a robot placed after it had been stepped elsewhere. `set_position` flags the
        // change, so the step starts by moving the colliders with their bodies.
        for link in mb.links() {
            if let Some(rb) = phys.bodies.get_mut(link.rigid_body_handle()) {
                rb.set_position(*link.local_to_world(), true);
            }
        }
    }
}

/// Upright at (x, y) with yaw, lowest point at z = 0.
pub(crate) fn place_standing(
    phys: &mut PhysicsWorld,
    robot: &mut Robot,
    x: f64,
    y: f64,
    yaw_deg: f64,
) {
    let pose = upright(robot, Vector3::new(x, y, 0.0), yaw_deg);
    set_root_pose(phys, robot, pose);
    seat(phys, robot);
}

/// Shifts the robot vertically so its lowest point is at z = 0.
fn seat(phys: &mut PhysicsWorld, robot: &mut Robot) {
    let low = robot.lowest_point(phys);
    if low.is_finite() {
        let mut pose = robot.torso_pose(phys);
        pose.translation.vector.z -= low;
        set_root_pose(phys, robot, pose);
    }
}

/// Sets joint angles (radians, clamped to the stops) with zero velocities, torso position
/// kept and its orientation kept or set to `torso`, then re-seats the robot on the ground if
/// `standing`. All-or-nothing: names and numbers are
/// checked before anything changes.
pub(crate) fn set_joint_angles(
    phys: &mut PhysicsWorld,
    robot: &mut Robot,
    angles: &[(&str, f64)],
    standing: bool,
    torso: Option<UnitQuaternion<f64>>,
) -> Result<(), WorldError> {
    let mut targets = Vec::with_capacity(angles.len());
    for &(name, a) in angles {
        if !a.is_finite() {
            return Err(WorldError::NonFinite {
                what: format!("angle of {name}"),
            });
        }
        let d = resolve(robot, name).ok_or_else(|| WorldError::UnknownJoint(name.to_string()))?;
        let dof = &robot.dofs[d];
        targets.push((d, a.clamp(dof.lo, dof.hi)));
    }
    // Generalized displacement per multibody: target − current on each named DoF, 0 elsewhere.
    let mut disp: Vec<(MultibodyIndex, usize, f32)> = Vec::with_capacity(targets.len());
    for (d, target) in targets {
        let dof = &robot.dofs[d];
        let (q, _) = Robot::dof_state(phys, dof);
        let Some((mb, assembly)) = Robot::dof_slot(phys, dof) else {
            continue;
        };
        disp.push((mb, assembly, (target - q) as f32));
    }
    for tree in &robot.trees {
        let Some(id) = phys
            .multibody_joints
            .rigid_body_link(robot.links[tree.root].handle)
            .map(|l| l.multibody)
        else {
            continue;
        };
        if let Some(mb) = phys.multibody_joints.get_multibody_mut(id) {
            let mut v = vec![0.0f32; mb.ndofs()];
            for &(_, a, dq) in disp.iter().filter(|(m, _, _)| *m == id) {
                if let Some(slot) = v.get_mut(a) {
                    *slot += dq;
                }
            }
            mb.apply_displacements(&v);
        }
    }
    let root = robot.links[robot.root].handle;
    let mut pose = pose_from_r(phys.bodies[root].position());
    if let Some(q) = torso {
        pose.rotation = q;
    }
    set_root_pose(phys, robot, pose);
    if standing {
        seat(phys, robot);
    }
    Ok(())
}

/// The DoF index for a perceptor or effector name (`NAME:2` = a universal joint's axis 2).
fn resolve(robot: &Robot, name: &str) -> Option<usize> {
    let (base, axis) = match name.rsplit_once(':') {
        Some((b, "1")) => (b, 0),
        Some((b, "2")) => (b, 1),
        _ => (name, 0),
    };
    let j = robot
        .joints
        .iter()
        .find(|j| j.perceptor.as_deref() == Some(base) || j.effector.as_deref() == Some(base))?;
    match j.kind {
        Kind::Fixed => None,
        Kind::Hinge if axis != 0 => None,
        _ => j.dofs.get(axis).copied(),
    }
}
