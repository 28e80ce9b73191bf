//! The limbs articulation ([`super::Articulation::Limbs`]): a robot as several multibodies.
//!
//! rapier's multibody step builds a dense mass matrix over all DoFs of a multibody for every
//! link (cost ~ links × DoFs²), so one 28-DoF Nao costs 1.6 times what an 8-DoF torso with
//! its head and four 10-12-DoF limbs do. A limb's multibody is rooted at a small virtual body
//! at the limb's first hinge, welded to the torso by one fixed impulse joint; the hinge itself
//! stays a multibody DoF, so its servo is the same implicit damping as every other joint's.
//! (rapier 0.36's velocity motor on an impulse joint whose body belongs to a multibody has no
//! effect, so the hinge cannot be the impulse joint; and the weld converges only with several
//! PGS iterations, [`super::WorldConfig::pgs_iterations`].)

use nalgebra::{Isometry3, Translation3, Vector3};
use rapier3d::prelude::*;
use spark_rsg::PhysicsView;
use spark_rsg::robot::JointKind;

use super::WorldError;
use super::build::{inertia, insert_body};
use super::convert::{pose_from_r, pose_to_r, vec_to_r};
use super::robot::Link;

/// A limb gets its own multibody when the hinge joining it to the torso carries at least this
/// many DoFs (itself included): the Nao's legs (6-7) and arms (4), not its head (2), whose
/// own multibody would cost more in welding than it saves.
pub(crate) const LIMB_MIN_DOFS: usize = 3;

/// The virtual root's share of the limb's first body's mass.
const ROOT_MASS_SHARE: f64 = 0.01;

/// One multibody of a robot: the torso's, or a limb's welded to its parent.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Tree {
    /// Index in [`super::robot::Robot::links`] of its root.
    pub(crate) root: usize,
    /// For a limb: the body its root is welded to and the root's pose in that body's frame.
    pub(crate) weld: Option<(RigidBodyHandle, Isometry3<f64>)>,
}

/// DoFs of model joint `j` and of every joint below it.
pub(crate) fn subtree_dofs(model: &PhysicsView, j: usize) -> usize {
    let own = match model.joints[j].kind {
        JointKind::Hinge => 1,
        JointKind::Universal => 2,
        _ => 0,
    };
    let child = model.joints[j].child;
    own + (0..model.joints.len())
        .filter(|&k| child.is_some() && model.joints[k].parent == child)
        .map(|k| subtree_dofs(model, k))
        .sum::<usize>()
}

/// Adds the root of a limb whose first hinge joins model body `child` to `parent` at
/// `anchor`: a virtual body there, welded to the parent, its mass taken from the child so the
/// robot weighs what the model says. The caller hangs the hinge from the returned root.
pub(crate) fn weld_root(
    phys: &mut PhysicsWorld,
    model: &PhysicsView,
    child: usize,
    links: &mut Vec<Link>,
    parent: RigidBodyHandle,
    anchor: Vector3<f64>,
    name: &str,
) -> Result<Tree, WorldError> {
    let body = &model.bodies[child];
    let (Some(m), Some(shape)) = (body.mass, body.shape) else {
        return Err(WorldError::InvalidModel(format!("joint {name}: bad child")));
    };
    let vm = ROOT_MASS_SHARE * m;
    let rest = inertia(m - vm, &shape)
        .ok_or_else(|| WorldError::InvalidModel(format!("joint {name}: bad child shape")))?;
    let child_handle = links[child].handle;
    phys.bodies[child_handle].set_additional_mass_properties(
        MassProperties::new(Vector::ZERO, (m - vm) as f32, vec_to_r(&rest)),
        true,
    );
    let parent_pose = pose_from_r(phys.bodies[parent].position());
    let vpose = Isometry3::from_parts(Translation3::from(anchor), parent_pose.rotation);
    let vh = insert_body(phys, &vpose, vm, Vector3::repeat(0.4 * vm * 0.01 * 0.01));
    links.push(Link {
        name: format!("{}#root", body.name),
        handle: vh,
        drag: (0.0, 0.0),
    });
    let weld = parent_pose.inverse() * vpose;
    let joint = GenericJointBuilder::new(JointAxesMask::LOCKED_FIXED_AXES)
        .local_frame1(pose_to_r(&weld))
        .contacts_enabled(false)
        .build();
    phys.impulse_joints.insert(parent, vh, joint, true);
    Ok(Tree {
        root: links.len() - 1,
        weld: Some((parent, weld)),
    })
}
