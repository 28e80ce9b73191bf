//! Model → multibodies: rapier multibodies rooted at the torso, built generically from a
//! spark-rsg [`PhysicsView`] (any Nao type, or any other tree of hinge, universal and fixed
//! joints).
//!
//! With [`super::Articulation::Limbs`] each limb is a multibody of its own ([`super::limbs`]).

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use rapier3d::prelude::*;
use smol_str::SmolStr;
use spark_rsg::PhysicsView;
use spark_rsg::robot::{JointKind, SensorKind, Shape};

use super::WorldError;
use super::contact;
use super::convert::{pose_from_r, pose_to_r, vec_to_r};
use super::limbs::{self, Tree};
use super::robot::{Dof, Frp, JointInfo, Kind, Link, Robot, SenseItem};

/// Builds the robot with its torso at the origin in the model's orientation. The caller places it.
pub(crate) fn build_robot(
    phys: &mut PhysicsWorld,
    model: &PhysicsView,
    group_bit: u32,
    friction: f64,
    split_limbs: bool,
) -> Result<Robot, WorldError> {
    let bad = |m: String| Err(WorldError::InvalidModel(m));
    if model.bodies.is_empty() {
        return bad("no bodies".into());
    }
    // Tree structure: each body is the child of at most one joint; exactly one root.
    let mut parent_joint: Vec<Option<usize>> = vec![None; model.bodies.len()];
    for (j, joint) in model.joints.iter().enumerate() {
        let name = joint.perceptor.clone().unwrap_or_else(|| format!("#{j}"));
        let (Some(c), Some(p)) = (joint.child, joint.parent) else {
            return bad(format!("joint {name} is not attached to two bodies"));
        };
        if c >= model.bodies.len() || p >= model.bodies.len() || c == p {
            return bad(format!("joint {name} has bad body indices"));
        }
        if parent_joint[c].replace(j).is_some() {
            return bad(format!(
                "body {} is the child of two joints",
                model.bodies[c].name
            ));
        }
    }
    let roots: Vec<usize> = (0..model.bodies.len())
        .filter(|&b| parent_joint[b].is_none())
        .collect();
    let &[root] = roots.as_slice() else {
        return bad(format!("{} root bodies (need one)", roots.len()));
    };
    let root_pose0 = model.bodies[root].pose;
    // Bring the model's torso to the origin, keeping the model's orientation.
    let to_origin = Isometry3::from_parts(
        Translation3::from(-root_pose0.translation.vector),
        UnitQuaternion::identity(),
    );
    let groups = contact::robot_groups(group_bit);

    let mut links = Vec::with_capacity(model.bodies.len());
    for b in &model.bodies {
        let (Some(mass), Some(shape)) = (b.mass, b.shape) else {
            return bad(format!("body {} has no mass or shape", b.name));
        };
        if !(mass.is_finite() && mass > 0.0) {
            return bad(format!("body {} has mass {mass}", b.name));
        }
        let inertia = inertia(mass, &shape)
            .ok_or_else(|| WorldError::InvalidModel(format!("body {}: bad shape", b.name)))?;
        let handle = insert_body(phys, &(to_origin * b.pose), mass, inertia);
        let drag = b.drag.unwrap_or_default();
        links.push(Link {
            name: b.name.clone(),
            handle,
            drag: (drag.linear.unwrap_or(0.0), drag.angular.unwrap_or(0.0)),
        });
    }

    let mut colliders = Vec::new();
    let mut collider_link = Vec::new();
    let mut sc_boxes = Vec::new();
    for c in &model.colliders {
        let (Some(b), Some(shape)) = (c.body, c.shape) else {
            tracing::debug!(collider = ?c.name, "collider without body or shape skipped");
            continue;
        };
        let Some(shared) = contact::shape(&shape) else {
            continue;
        };
        let local = model.bodies[b].pose.inverse() * c.pose * contact::shape_frame(&shape);
        let builder = contact::robot_collider(shared, pose_to_r(&local), groups, friction);
        let h = phys
            .colliders
            .insert_with_parent(builder, links[b].handle, &mut phys.bodies);
        colliders.push(h);
        collider_link.push((h, b));
        if matches!(shape, Shape::Box { .. }) {
            sc_boxes.push(super::selfcol::ScBox {
                handle: h,
                name: c.name.clone(),
                not_collide_with: c.not_collide_with.clone(),
                freeze: c.freeze_effectors.clone(),
            });
        }
    }

    // Joints, inserted from the root outwards so every child joins its parent's multibody.
    let mut dofs = Vec::new();
    let mut trees = vec![Tree { root, weld: None }];
    let mut joints: Vec<Option<JointInfo>> = (0..model.joints.len()).map(|_| None).collect();
    let mut queue = vec![root];
    let mut qi = 0;
    while qi < queue.len() {
        let body = queue[qi];
        qi += 1;
        for (j, joint) in model.joints.iter().enumerate() {
            if joint.parent != Some(body) {
                continue;
            }
            let cut = split_limbs
                && body == root
                && joint.kind == JointKind::Hinge
                && limbs::subtree_dofs(model, j) >= limbs::LIMB_MIN_DOFS;
            let tree = cut.then_some(&mut trees);
            let info = add_joint(phys, model, j, &to_origin, &mut links, &mut dofs, tree)?;
            joints[j] = Some(info);
            queue.push(joint.child.unwrap_or(0));
        }
    }
    if queue.len() != model.bodies.len() {
        return bad("the joints do not connect every body to the torso".into());
    }
    let joints: Vec<JointInfo> = joints.into_iter().flatten().collect();
    for tree in &trees {
        if let Some(link) = phys
            .multibody_joints
            .rigid_body_link(links[tree.root].handle)
            .copied()
            && let Some(mb) = phys.multibody_joints.get_multibody_mut(link.multibody)
        {
            // rapier damps a free root by default; SimSpark has only the explicit drag.
            mb.damping_mut().fill(0.0);
        }
    }

    // Perceptors in scene (pre-)order: node ids grow in file order with imports inline.
    let mut ordered: Vec<(spark_rsg::NodeId, SenseItem)> = Vec::new();
    let mut frps = Vec::new();
    for (j, joint) in model.joints.iter().enumerate() {
        if joint.perceptor.is_some()
            && matches!(joint.kind, JointKind::Hinge | JointKind::Universal)
        {
            ordered.push((joint.node, SenseItem::Joint(j)));
        }
    }
    for s in &model.sensors {
        let name = SmolStr::new(s.name.as_deref().unwrap_or(""));
        let body = s.body.or_else(|| {
            model
                .bodies
                .iter()
                .position(|b| Some(&b.name) == s.part.as_ref())
        });
        let item = match (&s.kind, body) {
            (SensorKind::Gyro, Some(b)) => SenseItem::Gyro { name, link: b },
            (SensorKind::Accelerometer, Some(b)) => SenseItem::Acc { name, link: b },
            (SensorKind::ForceResistance, Some(b)) => {
                let cs = collider_link
                    .iter()
                    .filter(|(_, l)| *l == b)
                    .map(|(h, _)| *h)
                    .collect();
                frps.push(Frp {
                    name,
                    link: b,
                    colliders: cs,
                    f_sum: Vector3::zeros(),
                    p_sum: Vector3::zeros(),
                    w_sum: 0.0,
                    point: [0.0; 3],
                    force: [0.0; 3],
                    present: false,
                });
                SenseItem::Frp(frps.len() - 1)
            }
            (SensorKind::Vision(_), _) => SenseItem::Vision,
            _ => continue,
        };
        ordered.push((s.node, item));
    }
    // Every model joint was added (the tree check above), so `joints` keeps model indices.
    ordered.sort_by_key(|(n, _)| *n);
    let acc_link = ordered
        .iter()
        .find_map(|(_, it)| match it {
            SenseItem::Acc { link, .. } => Some(*link),
            _ => None,
        })
        .unwrap_or(root);
    let items = ordered.into_iter().map(|(_, it)| it).collect();

    Ok(Robot {
        group_bit,
        root,
        links,
        colliders,
        dofs,
        joints,
        items,
        frps,
        sc_boxes,
        root_rot0: root_pose0.rotation,
        acc_link,
        prev_linvel: Vector3::zeros(),
        acc: [0.0, 0.0, -super::GRAVITY_Z],
        acc_prev: [0.0, 0.0, -super::GRAVITY_Z],
        trees,
        damping_scratch: Vec::new(),
    })
}

/// Inserts one dynamic body with explicit mass properties (colliders are massless).
pub(super) fn insert_body(
    phys: &mut PhysicsWorld,
    pose: &Isometry3<f64>,
    mass: f64,
    inertia: Vector3<f64>,
) -> RigidBodyHandle {
    let mprops = MassProperties::new(Vector::ZERO, mass as f32, vec_to_r(&inertia));
    let rb = RigidBodyBuilder::dynamic()
        .pose(pose_to_r(pose))
        .additional_mass_properties(mprops)
        // A sleeping robot would not wake on a hinge command; SimSpark's wake-up is per body.
        .can_sleep(false)
        .build();
    phys.bodies.insert(rb)
}

/// Principal inertia of a uniform solid (ODE's `dMassSet*Total`), about its centre.
pub(super) fn inertia(m: f64, shape: &Shape) -> Option<Vector3<f64>> {
    let i = match *shape {
        Shape::Box { size } => Vector3::new(
            m * (size.y * size.y + size.z * size.z) / 12.0,
            m * (size.x * size.x + size.z * size.z) / 12.0,
            m * (size.x * size.x + size.y * size.y) / 12.0,
        ),
        Shape::Sphere { radius: r } => Vector3::repeat(0.4 * m * r * r),
        Shape::Capsule {
            radius: r,
            length: l,
        } => {
            let vc = std::f64::consts::PI * r * r * l;
            let vs = 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
            let (mc, ms) = (m * vc / (vc + vs), m * vs / (vc + vs));
            let ixy = mc * (0.25 * r * r + l * l / 12.0)
                + ms * (0.4 * r * r + 0.25 * l * l + 0.375 * l * r);
            Vector3::new(ixy, ixy, mc * 0.5 * r * r + ms * 0.4 * r * r)
        }
        Shape::Cylinder {
            radius: r,
            length: l,
        } => {
            let ixy = m * (3.0 * r * r + l * l) / 12.0;
            Vector3::new(ixy, ixy, 0.5 * m * r * r)
        }
        Shape::Plane { .. } => return None,
    };
    (i.iter().all(|v| v.is_finite() && *v > 0.0)).then_some(i)
}

/// A world frame at `anchor` whose x axis is `axis` (rapier's revolute DoF is about local x).
fn axis_frame(anchor: Vector3<f64>, axis: Vector3<f64>) -> Isometry3<f64> {
    let rot = UnitQuaternion::rotation_between(&Vector3::x(), &axis).unwrap_or_else(|| {
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI)
    });
    Isometry3::from_parts(Translation3::from(anchor), rot)
}

/// Adds model joint `j` (its parent already in the multibody) and returns its description.
fn add_joint(
    phys: &mut PhysicsWorld,
    model: &PhysicsView,
    j: usize,
    to_origin: &Isometry3<f64>,
    links: &mut Vec<Link>,
    dofs: &mut Vec<Dof>,
    new_tree: Option<&mut Vec<Tree>>,
) -> Result<JointInfo, WorldError> {
    let joint = &model.joints[j];
    let name = joint.perceptor.clone().unwrap_or_else(|| format!("#{j}"));
    let (child, parent) = (joint.child.unwrap_or(0), joint.parent.unwrap_or(0));
    let anchor = joint
        .anchor
        .map(|a| (to_origin * a).coords)
        .unwrap_or_else(|| (to_origin * model.bodies[child].pose).translation.vector);
    let axis_of = |k: usize| -> Result<(Vector3<f64>, &spark_rsg::robot::JointAxis), WorldError> {
        let ax = joint
            .axes
            .get(k)
            .ok_or_else(|| WorldError::InvalidModel(format!("joint {name}: axis {k} missing")))?;
        let d = ax.direction.unwrap_or_else(Vector3::x);
        let n = d.norm();
        if !(n.is_finite() && n > 1e-9) {
            return Err(WorldError::InvalidModel(format!("joint {name}: zero axis")));
        }
        Ok((d / n, ax))
    };
    let info = |kind, dofs| JointInfo {
        kind,
        perceptor: joint.perceptor.as_deref().map(SmolStr::new),
        effector: joint.effector.clone(),
        effector_key: joint.effector.as_deref().map_or(0, super::motor::name_key),
        dofs,
    };
    let pose_of = |phys: &PhysicsWorld, h: RigidBodyHandle| pose_from_r(phys.bodies[h].position());
    match joint.kind {
        JointKind::Hinge => {
            let (axis, ax) = axis_of(0)?;
            let (mut p, c) = (links[parent].handle, links[child].handle);
            if let Some(trees) = new_tree {
                // The hinge hangs from the limb's welded root instead of the parent.
                let root = limbs::weld_root(phys, model, child, links, p, anchor, &name)?;
                trees.push(root);
                p = links[root.root].handle;
            }
            let d = revolute(phys, p, c, anchor, axis, ax, &name)?;
            dofs.push(d);
            Ok(info(Kind::Hinge, vec![dofs.len() - 1]))
        }
        JointKind::Universal => {
            // rapier multibodies cannot integrate two free angular DoFs in one joint, so a
            // universal joint is two hinges through a small virtual link at the anchor. ODE
            // fixes axis 1 on body1 (the child) and axis 2 on body2 (the parent): the chain is
            // parent →(axis 2)→ virtual →(axis 1)→ child.
            let (axis1, ax1) = axis_of(0)?;
            let (axis2, ax2) = axis_of(1)?;
            let child_mass = model.bodies[child].mass.unwrap_or(0.1);
            let vpose = Isometry3::from_parts(
                Translation3::from(anchor),
                pose_of(phys, links[parent].handle).rotation,
            );
            let vm = (0.01 * child_mass).max(1e-3);
            let vh = insert_body(phys, &vpose, vm, Vector3::repeat(0.4 * vm * 0.01 * 0.01));
            links.push(Link {
                name: format!("{}#ujoint", model.bodies[child].name),
                handle: vh,
                drag: (0.0, 0.0),
            });
            let d2 = revolute(phys, links[parent].handle, vh, anchor, axis2, ax2, &name)?;
            let d1 = revolute(phys, vh, links[child].handle, anchor, axis1, ax1, &name)?;
            dofs.push(d1);
            dofs.push(d2);
            Ok(info(Kind::Universal, vec![dofs.len() - 2, dofs.len() - 1]))
        }
        JointKind::Fixed => {
            let (p, c) = (links[parent].handle, links[child].handle);
            let frame =
                Isometry3::from_parts(Translation3::from(anchor), UnitQuaternion::identity());
            let f1 = pose_of(phys, p).inverse() * frame;
            let f2 = pose_of(phys, c).inverse() * frame;
            let g = GenericJointBuilder::new(JointAxesMask::LOCKED_FIXED_AXES)
                .local_frame1(pose_to_r(&f1))
                .local_frame2(pose_to_r(&f2))
                .contacts_enabled(false)
                .build();
            phys.multibody_joints
                .insert(p, c, g, true)
                .ok_or_else(|| WorldError::InvalidModel(format!("joint {name} closes a loop")))?;
            Ok(info(Kind::Fixed, vec![]))
        }
        ref k => Err(WorldError::InvalidModel(format!(
            "joint {name}: {} joints are not supported",
            k.as_str()
        ))),
    }
}

/// One revolute multibody joint, angle 0 at the current poses.
fn revolute(
    phys: &mut PhysicsWorld,
    parent: RigidBodyHandle,
    child: RigidBodyHandle,
    anchor: Vector3<f64>,
    axis: Vector3<f64>,
    ax: &spark_rsg::robot::JointAxis,
    name: &str,
) -> Result<Dof, WorldError> {
    let frame = axis_frame(anchor, axis);
    let pp = pose_from_r(phys.bodies[parent].position());
    let cp = pose_from_r(phys.bodies[child].position());
    let f1 = pp.inverse() * frame;
    let f2 = cp.inverse() * frame;
    let lo = ax
        .low_stop_deg
        .map(f64::to_radians)
        .unwrap_or(f64::NEG_INFINITY);
    let hi = ax
        .high_stop_deg
        .map(f64::to_radians)
        .unwrap_or(f64::INFINITY);
    let mut b = GenericJointBuilder::new(JointAxesMask::LOCKED_REVOLUTE_AXES)
        .local_frame1(pose_to_r(&f1))
        .local_frame2(pose_to_r(&f2))
        .contacts_enabled(false);
    if lo.is_finite() && hi.is_finite() && lo <= hi {
        b = b.limits(JointAxis::AngX, [lo as f32, hi as f32]);
    }
    phys.multibody_joints
        .insert(parent, child, b.build(), true)
        .ok_or_else(|| WorldError::InvalidModel(format!("joint {name} closes a loop")))?;
    let (lo, hi) = if lo <= hi {
        (lo, hi)
    } else {
        (f64::NEG_INFINITY, f64::INFINITY)
    };
    Ok(Dof {
        child,
        parent,
        axis_parent: pp.rotation.inverse() * axis,
        lo,
        hi,
        max_speed: ax.max_speed.map(f64::abs).unwrap_or(f64::INFINITY),
        fmax: ax.max_motor_force.map(f64::abs).unwrap_or(0.0),
        v_cmd: 0.0,
        frozen: false,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inertia_of_uniform_solids() {
        let b = inertia(
            12.0,
            &Shape::Box {
                size: Vector3::new(1.0, 2.0, 3.0),
            },
        )
        .unwrap();
        assert!((b - Vector3::new(13.0, 10.0, 5.0)).norm() < 1e-12);
        let s = inertia(2.5, &Shape::Sphere { radius: 2.0 }).unwrap();
        assert!((s - Vector3::repeat(4.0)).norm() < 1e-12);
        // A capsule without a cylinder is a sphere.
        let c = inertia(
            2.5,
            &Shape::Capsule {
                radius: 2.0,
                length: 0.0,
            },
        )
        .unwrap();
        assert!((c - s).norm() < 1e-12);
        // A long capsule is close to a cylinder of the same length.
        let c = inertia(
            1.0,
            &Shape::Capsule {
                radius: 0.001,
                length: 1.0,
            },
        )
        .unwrap();
        assert!((c.x - 1.0 / 12.0).abs() < 1e-3);
        assert!(inertia(1.0, &Shape::Sphere { radius: 0.0 }).is_none());
    }

    #[test]
    fn axis_frame_puts_x_on_the_axis() {
        for axis in [
            Vector3::x(),
            -Vector3::x(),
            Vector3::new(-1.0, 0.0, 1.0).normalize(),
        ] {
            let f = axis_frame(Vector3::new(1.0, 2.0, 3.0), axis);
            assert!((f.rotation * Vector3::x() - axis).norm() < 1e-9);
            assert_eq!(f.translation.vector, Vector3::new(1.0, 2.0, 3.0));
        }
    }

    #[test]
    fn a_model_that_is_not_one_tree_is_rejected() {
        let mut world = PhysicsWorld::new();
        let empty = PhysicsView::default();
        assert!(matches!(
            build_robot(&mut world, &empty, 1, 1.0, true),
            Err(WorldError::InvalidModel(_))
        ));
        let mut nao =
            spark_rsg::load_robot(&spark_rsg::SearchPath::new(), spark_rsg::NAO, &[]).unwrap();
        nao.joints.remove(0); // the neck: head and neck are cut off the torso
        assert!(matches!(
            build_robot(&mut world, &nao, 1, 1.0, true),
            Err(WorldError::InvalidModel(_))
        ));
    }
}
