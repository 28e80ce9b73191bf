//! Placement: spawn, beam/init, trainer moves and the joint-angle training extension.
//!
//! Every placement moves the whole robot rigidly and zeroes every body's velocity, leaving the
//! joints as they are (SimSpark's `MoveAndRotateAgent`), with positions and rotations through
//! `float` as SimSpark's scene graph hands them to ODE. Where the robot goes depends on the
//! spawn mode ([`super::Spawn`]): standing exactly on its soles, or SimSpark's torso at 0.4 m
//! whatever the leg length (quirk 11).

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

use super::WorldError;
use super::build::pose32;
use super::robot::{Kind, Robot};
use spark_physics::Dynamics;

/// Torso height SimSpark's init and beam use (`AgentRadius`, §3.3-§3.4).
pub(crate) const SIMSPARK_TORSO_Z: f64 = 0.4;

/// Upright torso pose at `pos` with yaw `yaw_deg` about world z (0 = the model's orientation,
/// whose forward axis, local +y, is world +y).
pub(crate) fn upright(robot: &Robot, pos: Vector3<f64>, yaw_deg: f64) -> Isometry3<f64> {
    let yaw = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw_deg.to_radians());
    Isometry3::from_parts(Translation3::from(pos), yaw * robot.root_rot0)
}

/// Moves the whole robot rigidly so its torso has `pose`, zeroing every velocity; `wake`
/// also wakes sleeping bodies (SimSpark's placements do not).
pub(crate) fn set_root_pose(d: &mut Dynamics, robot: &mut Robot, pose: Isometry3<f64>, wake: bool) {
    let m = pose * robot.torso_pose(d).inverse();
    for link in &robot.links {
        let p = pose32(&(m * d.body(link.body).pose()));
        let b = d.body_mut(link.body);
        b.set_pose(&p);
        b.stop();
        if wake {
            d.enable(link.body);
        }
    }
}

/// Upright at (x, y) with yaw: soles on the ground (`standing`, resting in the surface
/// layer) or SimSpark's torso height.
pub(crate) fn place(d: &mut Dynamics, robot: &mut Robot, x: f64, y: f64, yaw: f64, standing: bool) {
    let z = if standing { 0.0 } else { SIMSPARK_TORSO_Z };
    let pose = upright(robot, Vector3::new(x, y, z), yaw);
    set_root_pose(d, robot, pose, standing);
    if standing {
        seat(d, robot);
    }
}

/// Shifts the robot vertically so its lowest point rests in the ground's surface layer
/// (`surface_layer` below z = 0, where ODE's contact holds without pushing): the robot is in
/// contact from the first step and does not settle.
fn seat(d: &mut Dynamics, robot: &mut Robot) {
    let low = robot.lowest_point(d);
    if low.is_finite() {
        let mut pose = robot.torso_pose(d);
        pose.translation.vector.z -= low + d.params.contact.surface_layer;
        set_root_pose(d, robot, pose, true);
    }
}

/// The child's pose in its parent's frame for joint angles `q` (rad, per DoF of the joint).
fn joint_transform(robot: &Robot, ji: usize, q: [f64; 2]) -> Isometry3<f64> {
    let info = &robot.joints[ji];
    let about = |axis: &Vector3<f64>, angle: f64| {
        let r = UnitQuaternion::from_axis_angle(&nalgebra::Unit::new_normalize(*axis), angle);
        let a = Translation3::from(info.anchor);
        a * r * a.inverse()
    };
    match info.kind {
        Kind::Hinge => about(&info.axes[0], q[0]) * info.rest,
        // Axis 2 is fixed in the parent; axis 1 turns with it.
        Kind::Universal => about(&info.axes[1], q[1]) * about(&info.axes[0], q[0]) * info.rest,
        Kind::Fixed => info.rest,
    }
}

/// Sets joint angles (radians, clamped to the stops) with zero velocities, torso position
/// kept and its orientation kept or set to `torso`, then re-seats the robot on the ground if
/// `standing`. All-or-nothing: names and numbers are checked before anything changes.
pub(crate) fn set_joint_angles(
    d: &mut Dynamics,
    robot: &mut Robot,
    angles: &[(&str, f64)],
    standing: bool,
    torso: Option<UnitQuaternion<f64>>,
) -> Result<(), WorldError> {
    let mut q: Vec<f64> = robot
        .dofs
        .iter()
        .map(|dof| d.joint_angle(dof.joint, dof.axis))
        .collect();
    let mut targets = Vec::with_capacity(angles.len());
    for &(name, a) in angles {
        if !a.is_finite() {
            return Err(WorldError::NonFinite {
                what: format!("angle of {name}"),
            });
        }
        let i = resolve(robot, name).ok_or_else(|| WorldError::UnknownJoint(name.to_string()))?;
        let dof = &robot.dofs[i];
        targets.push((i, a.clamp(dof.lo, dof.hi)));
    }
    for (i, a) in targets {
        q[i] = a;
    }
    let mut root = robot.torso_pose(d);
    if let Some(t) = torso {
        root.rotation = t;
    }
    let mut poses = vec![Isometry3::identity(); robot.links.len()];
    for &(link, joint) in &robot.tree {
        poses[link] = match joint {
            None => root,
            Some(ji) => {
                let info = &robot.joints[ji];
                let mut qj = [0.0; 2];
                for (k, &di) in info.dofs.iter().enumerate().take(2) {
                    qj[k] = q[di];
                }
                poses[info.parent] * joint_transform(robot, ji, qj)
            }
        };
    }
    for (link, pose) in robot.links.iter().zip(&poses) {
        let b = d.body_mut(link.body);
        b.set_pose(&pose32(pose));
        b.stop();
        d.enable(link.body);
    }
    if standing {
        seat(d, robot);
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
