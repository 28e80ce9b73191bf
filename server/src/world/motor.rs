//! Joint commands (SimSpark's hinge and universal joint effectors, §3.2) and per-body drag.
//!
//! A command is written straight into the joint motor's target velocity, as SimSpark's
//! effector writes ODE's `dParamVel`: clamped to the joint's max speed, through `float`, not
//! written while the joint sits at or past a stop (the 0.7.3 range guard), 0 while the joint is
//! frozen by the self-collision rule; a non-zero command wakes the child body if ODE's
//! auto-disable put it to sleep. The motor itself is the dynamics' velocity row with its force
//! bound (`dynamics::limot`).

use super::WorldError;
use super::build::f32r;
use super::robot::{Kind, Robot};
use spark_physics::Dynamics;

/// Stores a hinge command.
pub(crate) fn command_hinge(
    d: &mut Dynamics,
    robot: &mut Robot,
    effector: &str,
    rad_s: f64,
    guard: bool,
) -> Result<(), WorldError> {
    let (dof, _) = joint_dofs(robot, effector, Kind::Hinge)?;
    command_dof(d, robot, dof, rad_s, guard, effector);
    Ok(())
}

/// Stores a universal joint command (axis 1, axis 2).
pub(crate) fn command_universal(
    d: &mut Dynamics,
    robot: &mut Robot,
    effector: &str,
    rad_s: [f64; 2],
    guard: bool,
) -> Result<(), WorldError> {
    let (d1, d2) = joint_dofs(robot, effector, Kind::Universal)?;
    command_dof(d, robot, d1, rad_s[0], guard, effector);
    if let Some(d2) = d2 {
        command_dof(d, robot, d2, rad_s[1], guard, effector);
    }
    Ok(())
}

/// The DoF indices (axis 1, axis 2) of the joint driven by `effector`, checking its kind.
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

fn command_dof(d: &mut Dynamics, robot: &mut Robot, i: usize, v: f64, guard: bool, eff: &str) {
    let dof = &robot.dofs[i];
    let (joint, axis) = (dof.joint, dof.axis);
    if dof.frozen {
        set_velocity(d, joint, axis, 0.0);
        return;
    }
    if guard {
        let q = d.joint_angle(joint, axis);
        // Strictly inside: replays of SimSpark's walks disagree within 0.3 s with an
        // inclusive test, one that only blocks pushing into the stop, or no guard.
        if q.is_nan() || q <= dof.lo || q >= dof.hi {
            tracing::trace!(effector = eff, q, "range guard: command at a stop ignored");
            return;
        }
    }
    let max = dof.max_speed;
    let clamped = if v > 0.0 { v.min(max) } else { v.max(-max) };
    set_velocity(d, joint, axis, f32r(clamped));
    if v != 0.0 {
        let child = d.joint(joint).b1;
        if !d.body(child).enabled {
            d.enable(child);
        }
    }
}

/// Writes a motor's target velocity.
pub(crate) fn set_velocity(d: &mut Dynamics, joint: usize, axis: usize, v: f64) {
    if let Some(l) = d.joint_mut(joint).limots_mut().get_mut(axis) {
        l.vel = v;
    }
}

/// SimSpark's `DragController`, every pre-physics: force −linear·v and torque −angular·ω from
/// the velocities the last step left (read as `float`).
pub(crate) fn apply_drag(d: &mut Dynamics, robot: &Robot) {
    for link in &robot.links {
        let (lin, ang) = link.drag;
        if lin <= 0.0 && ang <= 0.0 {
            continue;
        }
        let b = d.body_mut(link.body);
        if lin > 0.0 {
            b.force -= b.lin_vel.map(f32r) * lin;
        }
        if ang > 0.0 {
            b.torque -= b.ang_vel.map(f32r) * ang;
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
