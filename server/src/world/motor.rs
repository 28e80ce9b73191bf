//! Joint motors (SimSpark's hinge effector, §3.2) and per-body drag.
//!
//! ODE's motor drives the joint towards a target velocity with at most FMax. rapier's own joint
//! motors on multibodies are solved iteratively and drift (PHYSICS-NOTES.md), so the motor is
//! written as what the articulated-body solver integrates implicitly: a damping `d` on the DoF
//! (force −d·q̇⁺, implicit) plus a feed-forward torque d·v_cmd about the hinge axis (plus on
//! the child, minus on the parent, so only that DoF feels it). Together: d·(v_cmd − q̇⁺), a
//! velocity servo of gain `d`. With `D` the configured gain, `d = D` while `D·|v_cmd − q̇|` stays
//! within FMax, else `d = FMax / |v_cmd − q̇|`, so the torque at the current velocity is exactly
//! FMax — the cap is real (a 0.2 N·m cap lets the Nao collapse, 10 N·m holds it).
//!
//! rapier keeps user forces until they are reset, so every substep starts by resetting them.

use rapier3d::prelude::*;

use super::WorldError;
use super::convert::{rot_from_r, vec_from_r, vec_to_r};
use super::robot::{Kind, Robot};

/// Stores a hinge command (clamped to the joint's max speed; ignored while the joint is at or
/// past a stop if `guard`).
pub(crate) fn command_hinge(
    phys: &PhysicsWorld,
    robot: &mut Robot,
    effector: &str,
    rad_s: f64,
    guard: bool,
) -> Result<(), WorldError> {
    let (d, _) = joint_dofs(robot, effector, Kind::Hinge)?;
    command_dof(phys, robot, d, rad_s, guard, effector);
    Ok(())
}

/// Stores a universal joint command (axis 1, axis 2).
pub(crate) fn command_universal(
    phys: &PhysicsWorld,
    robot: &mut Robot,
    effector: &str,
    rad_s: [f64; 2],
    guard: bool,
) -> Result<(), WorldError> {
    let (d1, d2) = joint_dofs(robot, effector, Kind::Universal)?;
    command_dof(phys, robot, d1, rad_s[0], guard, effector);
    if let Some(d2) = d2 {
        command_dof(phys, robot, d2, rad_s[1], guard, effector);
    }
    Ok(())
}

/// The DoF indices (axis 1, axis 2) of the joint driven by `effector`, checking its kind.
/// By value, not a `Vec`: agents send one command per joint every cycle.
fn joint_dofs(
    robot: &Robot,
    effector: &str,
    kind: Kind,
) -> Result<(usize, Option<usize>), WorldError> {
    let key = name_key(effector);
    let j = robot
        .joints
        .iter()
        .find(|j| {
            if key != 0 {
                j.effector_key == key
            } else {
                j.effector.as_deref() == Some(effector)
            }
        })
        .ok_or_else(|| WorldError::UnknownEffector(effector.to_string()))?;
    if j.kind != kind {
        return Err(WorldError::WrongJointKind {
            effector: effector.to_string(),
            kind: j.kind.name(),
        });
    }
    match j.dofs.as_slice() {
        [d] => Ok((*d, None)),
        [d1, d2] => Ok((*d1, Some(*d2))),
        _ => Err(WorldError::WrongJointKind {
            effector: effector.to_string(),
            kind: j.kind.name(),
        }),
    }
}

/// A name of at most 7 bytes as one integer: its bytes and, in the top byte, its length + 1,
/// so equal keys mean equal names; 0 for a longer name (compared as a string instead).
pub(crate) fn name_key(name: &str) -> u64 {
    let b = name.as_bytes();
    if b.len() > 7 {
        return 0;
    }
    let mut bytes = [0u8; 8];
    bytes[..b.len()].copy_from_slice(b);
    bytes[7] = b.len() as u8 + 1;
    u64::from_le_bytes(bytes)
}

fn command_dof(phys: &PhysicsWorld, robot: &mut Robot, d: usize, v: f64, guard: bool, eff: &str) {
    let dof = &mut robot.dofs[d];
    if dof.frozen {
        dof.v_cmd = 0.0;
        return;
    }
    if guard {
        let (q, _) = Robot::dof_state(phys, dof);
        if q.is_nan() || q <= dof.lo || q >= dof.hi {
            tracing::trace!(effector = eff, q, "range guard: command at a stop ignored");
            return;
        }
    }
    dof.v_cmd = v.clamp(-dof.max_speed, dof.max_speed);
}

/// Sets this substep's motor damping and torques and the drag, after resetting user forces.
///
/// rapier's joint limits engage only once a joint is already past its stop, so a motor driving
/// into a stop would overshoot by up to one step's travel and bounce back every other step. The
/// servo's target is therefore also limited to the velocity that reaches the stop within this
/// substep (`h`); the joint then rests on the stop held by the motor (up to FMax), as an ODE
/// motor pushing into its stop does, and rapier's limit still catches anything stronger.
pub(crate) fn apply(phys: &mut PhysicsWorld, robot: &mut Robot, gain: f64, h: f64) {
    for link in &robot.links {
        let Some(rb) = phys.bodies.get_mut(link.handle) else {
            continue;
        };
        rb.reset_forces(false);
        rb.reset_torques(false);
        let (lin, ang) = link.drag;
        if lin != 0.0 || ang != 0.0 {
            let v = vec_from_r(rb.linvel());
            let w = vec_from_r(rb.angvel());
            rb.add_force(vec_to_r(&(v * -lin)), false);
            rb.add_torque(vec_to_r(&(w * -ang)), false);
        }
    }
    // (multibody, assembly id, damping) per multibody DoF, computed before any multibody is
    // borrowed mutably, in a buffer the robot keeps (no allocation per robot and substep).
    let damping = &mut robot.damping_scratch;
    damping.clear();
    for dof in &robot.dofs {
        let (q, qd) = Robot::dof_state(phys, dof);
        let v_target = dof.v_cmd.clamp((dof.lo - q) / h, (dof.hi - q) / h);
        let err = (v_target - qd).abs();
        let d = if gain * err > dof.fmax {
            dof.fmax / err
        } else {
            gain
        };
        let d = if d.is_finite() { d } else { 0.0 };
        let Some((mb, assembly)) = Robot::dof_slot(phys, dof) else {
            continue;
        };
        damping.push((mb, assembly, d));
        if v_target != 0.0 && d != 0.0 {
            let parent_rot = rot_from_r(*phys.bodies[dof.parent].rotation());
            let tau = vec_to_r(&(parent_rot * dof.axis_parent * (d * v_target)));
            phys.bodies[dof.child].add_torque(tau, false);
            phys.bodies[dof.parent].add_torque(-tau, false);
        }
    }
    for &(mb, assembly, d) in damping.iter() {
        if let Some(mb) = phys.multibody_joints.get_multibody_mut(mb) {
            let dv = mb.damping_mut();
            if assembly < dv.len() {
                dv[assembly] = d as f32;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::name_key;

    #[test]
    fn name_keys_are_injective_up_to_seven_bytes() {
        let names = [
            "", "a", "a\0", "he1", "he2", "lle1", "rle1", "lle10", "abcdefg",
        ];
        for (i, a) in names.iter().enumerate() {
            assert_ne!(name_key(a), 0, "{a:?}");
            for b in &names[i + 1..] {
                assert_ne!(name_key(a), name_key(b), "{a:?} {b:?}");
            }
        }
        assert_eq!(name_key("abcdefgh"), 0);
    }
}
