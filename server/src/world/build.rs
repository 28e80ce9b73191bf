//! Model → bodies and joints, as SimSpark builds a robot in ODE: one body per model body at its
//! model pose (the Nao's torso at (0, −1, 1.5)), joints set up in that pose so every angle
//! starts at 0, and every number passed through `float` on its way into ODE as SimSpark's
//! scene graph does (masses, sizes, anchors, stops, motor parameters).

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use smol_str::SmolStr;
use spark_rsg::PhysicsView;
use spark_rsg::robot::{JointAxis, JointKind, SensorKind, Shape};

use super::WorldError;
use super::robot::{Accel, Dof, Frp, JointInfo, Kind, Link, Robot, RobotCollider, SenseItem};
use spark_physics::collide::Geom;
use spark_physics::{Body, Dynamics, Joint, LimitMotor, MassProps, Surface};

/// A number as SimSpark's float-typed scene graph hands it to ODE.
pub(crate) fn f32r(v: f64) -> f64 {
    f64::from(v as f32)
}

fn v32(v: &Vector3<f64>) -> Vector3<f64> {
    v.map(f32r)
}

/// A pose with its translation and rotation rounded through `float` (SimSpark's placements
/// and build go through salt's float matrices).
pub(crate) fn pose32(p: &Isometry3<f64>) -> Isometry3<f64> {
    let q = p.rotation.quaternion();
    let q = nalgebra::Quaternion::new(f32r(q.w), f32r(q.i), f32r(q.j), f32r(q.k));
    Isometry3::from_parts(
        Translation3::from(v32(&p.translation.vector)),
        UnitQuaternion::from_quaternion(q),
    )
}

/// Principal inertia of a uniform solid (ODE's `dMassSet*Total`), about its centre.
pub(crate) fn inertia(m: f64, shape: &Shape) -> Option<Vector3<f64>> {
    let i = match *shape {
        Shape::Box { size } => Vector3::new(
            m / 12.0 * (size.y * size.y + size.z * size.z),
            m / 12.0 * (size.x * size.x + size.z * size.z),
            m / 12.0 * (size.x * size.x + size.y * size.y),
        ),
        Shape::Sphere { radius: r } => Vector3::repeat(0.4 * m * r * r),
        Shape::Capsule {
            radius: r,
            length: l,
        } => {
            // dMassSetCapsule at density 1, then scaled to the total mass.
            let m1 = std::f64::consts::PI * r * r * l;
            let m2 = 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
            let ia = m1 * (0.25 * r * r + l * l / 12.0)
                + m2 * (0.4 * r * r + 0.375 * r * l + 0.25 * l * l);
            let ib = (m1 * 0.5 + m2 * 0.4) * r * r;
            let scale = m / (m1 + m2);
            Vector3::new(ia * scale, ia * scale, ib * scale)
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

/// A shape with float-rounded dimensions.
fn shape32(s: &Shape) -> Shape {
    match *s {
        Shape::Box { size } => Shape::Box { size: v32(&size) },
        Shape::Sphere { radius } => Shape::Sphere {
            radius: f32r(radius),
        },
        Shape::Capsule { radius, length } => Shape::Capsule {
            radius: f32r(radius),
            length: f32r(length),
        },
        Shape::Cylinder { radius, length } => Shape::Cylinder {
            radius: f32r(radius),
            length: f32r(length),
        },
        p @ Shape::Plane { .. } => p,
    }
}

/// The collision geometry of a model shape (cylinders collide as capsules; planes are not
/// robot geometry).
pub(crate) fn geom(s: &Shape) -> Option<Geom> {
    Some(match shape32(s) {
        Shape::Box { size } => Geom::Box(size),
        Shape::Sphere { radius } => Geom::Sphere(radius),
        Shape::Capsule { radius, length } | Shape::Cylinder { radius, length } => {
            Geom::Capsule(radius, length)
        }
        Shape::Plane { .. } => return None,
    })
}

/// A collider's surface: SimSpark's default handler (bounce 0.8 from 2 m/s, μ = ∞, slip value
/// 5e-3 with its mode off) changed by the model's handler calls, every value through `float`.
pub(crate) fn surface(s: Option<&spark_rsg::robot::Surface>) -> Surface {
    let mut bounce_mode = true;
    let mut bounce = 0.8f32;
    let mut bounce_vel = 2.0f32;
    let (mut erp_mode, mut erp) = (false, 0.0f32);
    let (mut cfm_mode, mut cfm) = (false, 0.0f32);
    let (mut slip_mode, mut slip) = (false, 5e-3f32);
    if let Some(s) = s {
        bounce_mode = s.bounce_mode.unwrap_or(bounce_mode);
        bounce = s.bounce.map_or(bounce, |v| (v as f32).max(0.0));
        bounce_vel = s.min_bounce_vel.map_or(bounce_vel, |v| (v as f32).max(0.0));
        erp_mode = s.soft_erp_mode.unwrap_or(erp_mode);
        erp = s.soft_erp.map_or(erp, |v| (v as f32).clamp(0.0, 1.0));
        cfm_mode = s.soft_cfm_mode.unwrap_or(cfm_mode);
        cfm = s.soft_cfm.map_or(cfm, |v| (v as f32).max(0.0));
        slip_mode = s.slip_mode.unwrap_or(slip_mode);
        slip = s.slip.map_or(slip, |v| v as f32);
    }
    Surface {
        mu: f64::INFINITY,
        soft_erp: erp_mode.then_some(f64::from(erp)),
        soft_cfm: cfm_mode.then_some(f64::from(cfm)),
        slip: slip_mode.then_some(f64::from(slip)),
        bounce: bounce_mode.then_some((f64::from(bounce), f64::from(bounce_vel))),
    }
}

/// Limit and motor of one joint axis from the model (SimSpark's hinge parameters; ODE's
/// defaults from the world ERP/CFM where the model sets nothing).
fn limot(ax: &JointAxis, erp: f64, cfm: f64, fmax_override: Option<f64>) -> LimitMotor {
    let mut l = LimitMotor::new(erp, cfm);
    let deg = |d: f64| f32r(d * (std::f64::consts::PI / 180.0));
    if let Some(v) = ax.low_stop_deg {
        l.lo_stop = deg(v);
    }
    if let Some(v) = ax.high_stop_deg {
        l.hi_stop = deg(v);
    }
    if let Some(v) = fmax_override.or(ax.max_motor_force).map(f32r)
        && v >= 0.0
    {
        l.fmax = v;
    }
    if let Some(v) = ax.cfm {
        l.normal_cfm = f32r(v);
    }
    if let Some(v) = ax.stop_cfm {
        l.stop_cfm = f32r(v);
    }
    if let Some(v) = ax.stop_erp {
        l.stop_erp = f32r(v);
    }
    if let Some(v) = ax.fudge_factor.map(f32r)
        && (0.0..=1.0).contains(&v)
    {
        l.fudge = v;
    }
    if let Some(v) = ax.bounce {
        l.bounce = f32r(v);
    }
    l
}

/// Builds the robot at its model pose. The caller places it.
pub(crate) fn build_robot(
    d: &mut Dynamics,
    model: &PhysicsView,
    fmax_override: Option<f64>,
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
    // Breadth-first from the root: parents before children.
    let mut order = vec![root];
    let mut qi = 0;
    while qi < order.len() {
        let b = order[qi];
        qi += 1;
        for joint in &model.joints {
            if joint.parent == Some(b)
                && let Some(c) = joint.child
            {
                order.push(c);
            }
        }
    }
    if order.len() != model.bodies.len() {
        return bad("the joints do not connect every body to the torso".into());
    }
    // Validate every body before touching the dynamics.
    let mut specs = Vec::with_capacity(model.bodies.len());
    for b in &model.bodies {
        let (Some(mass), Some(shape)) = (b.mass, b.shape) else {
            return bad(format!("body {} has no mass or shape", b.name));
        };
        let mass = f32r(mass);
        if !(mass.is_finite() && mass > 0.0) {
            return bad(format!("body {} has mass {mass}", b.name));
        }
        let inertia = inertia(mass, &shape32(&shape))
            .ok_or_else(|| WorldError::InvalidModel(format!("body {}: bad shape", b.name)))?;
        specs.push(MassProps::diagonal(mass, inertia));
    }
    let mut links: Vec<Link> = Vec::with_capacity(model.bodies.len());
    let mut body_of = vec![usize::MAX; model.bodies.len()];
    // Bodies in tree order (the torso first), links in model order.
    for &b in &order {
        let pose = pose32(&model.bodies[b].pose);
        let body = Body::new(&pose, specs[b]).ok_or_else(|| {
            WorldError::InvalidModel(format!("body {}: bad mass", model.bodies[b].name))
        })?;
        body_of[b] = d.add_body(body);
    }
    for (i, b) in model.bodies.iter().enumerate() {
        let drag = b.drag.unwrap_or_default();
        links.push(Link {
            name: b.name.clone(),
            body: body_of[i],
            drag: (
                f32r(drag.linear.unwrap_or(0.0)),
                f32r(drag.angular.unwrap_or(0.0)),
            ),
        });
    }

    // Joints, parents first.
    let (erp, cfm) = (d.params.erp, d.params.cfm);
    let mut joints: Vec<JointInfo> = Vec::new();
    let mut dofs: Vec<Dof> = Vec::new();
    let mut tree: Vec<(usize, Option<usize>)> = vec![(root, None)];
    let mut joint_of_model = vec![usize::MAX; model.joints.len()];
    for &b in &order[1..] {
        let j = parent_joint[b].expect("non-root bodies have a parent joint");
        let joint = &model.joints[j];
        let name = joint.perceptor.clone().unwrap_or_else(|| format!("#{j}"));
        let (child, parent) = (b, joint.parent.unwrap_or(root));
        let child_pose = d.body(body_of[child]).pose();
        let parent_pose = d.body(body_of[parent]).pose();
        let anchor = v32(&joint
            .anchor
            .map(|a| a.coords)
            .unwrap_or(child_pose.translation.vector));
        let axis_of = |k: usize| -> Result<(Vector3<f64>, &JointAxis), WorldError> {
            let ax = joint.axes.get(k).ok_or_else(|| {
                WorldError::InvalidModel(format!("joint {name}: axis {k} missing"))
            })?;
            let dir = v32(&ax.direction.unwrap_or_else(Vector3::x));
            let n = dir.norm();
            if !(n.is_finite() && n > 1e-9) {
                return Err(WorldError::InvalidModel(format!("joint {name}: zero axis")));
            }
            Ok((dir / n, ax))
        };
        let bodies = d.bodies();
        let (c, p) = (body_of[child], Some(body_of[parent]));
        let (dj, kind, axes, ndof) = match joint.kind {
            JointKind::Hinge => {
                let (axis, ax) = axis_of(0)?;
                let l = limot(ax, erp, cfm, fmax_override);
                let dj = Joint::hinge(bodies, c, p, &anchor, &axis, l);
                dofs.push(dof(ax, 0));
                (dj, Kind::Hinge, [axis, Vector3::zeros()], 1)
            }
            JointKind::Universal => {
                let (a1, ax1) = axis_of(0)?;
                let (a2, ax2) = axis_of(1)?;
                let l = [
                    limot(ax1, erp, cfm, fmax_override),
                    limot(ax2, erp, cfm, fmax_override),
                ];
                let dj = Joint::universal(bodies, c, p, &anchor, [&a1, &a2], l);
                dofs.push(dof(ax1, 0));
                dofs.push(dof(ax2, 1));
                (dj, Kind::Universal, [a1, a2], 2)
            }
            JointKind::Fixed => (
                Joint::fixed(bodies, c, p),
                Kind::Fixed,
                [Vector3::zeros(); 2],
                0,
            ),
            ref k => {
                return Err(WorldError::InvalidModel(format!(
                    "joint {name}: {} joints are not supported",
                    k.as_str()
                )));
            }
        };
        let ji = d.add_joint(dj);
        let first_dof = dofs.len() - ndof;
        for (k, dof) in dofs[first_dof..].iter_mut().enumerate() {
            dof.joint = ji;
            dof.axis = k;
        }
        let inv = parent_pose.inverse();
        joint_of_model[j] = joints.len();
        tree.push((child, Some(joints.len())));
        joints.push(JointInfo {
            kind,
            perceptor: joint.perceptor.as_deref().map(SmolStr::new),
            effector: joint.effector.clone(),
            effector_key: joint.effector.as_deref().map_or(0, super::motor::name_key),
            dofs: (first_dof..dofs.len()).collect(),
            parent,
            anchor: parent_pose.inverse_transform_point(&anchor.into()).coords,
            axes: [inv.rotation * axes[0], inv.rotation * axes[1]],
            rest: inv * child_pose,
        });
    }
    // Colliders.
    let mut colliders = Vec::new();
    for c in &model.colliders {
        let (Some(b), Some(shape)) = (c.body, c.shape) else {
            tracing::debug!(collider = ?c.name, "collider without body or shape skipped");
            continue;
        };
        let Some(g) = geom(&shape) else {
            continue;
        };
        let local = model.bodies[b].pose.inverse() * c.pose;
        colliders.push(RobotCollider {
            link: b,
            geom: g,
            local: pose32(&local),
            surface: surface(c.surfaces.first()),
            frp: None,
            name: c.name.clone(),
            not_collide_with: c.not_collide_with.clone(),
            freeze: c.freeze_effectors.clone(),
        });
    }

    // Perceptors in scene (pre-)order: node ids grow in file order with imports inline.
    let mut ordered: Vec<(spark_rsg::NodeId, SenseItem)> = Vec::new();
    let mut frps = Vec::new();
    for (j, joint) in model.joints.iter().enumerate() {
        if joint.perceptor.is_some()
            && matches!(joint.kind, JointKind::Hinge | JointKind::Universal)
            && joint_of_model[j] != usize::MAX
        {
            ordered.push((joint.node, SenseItem::Joint(joint_of_model[j])));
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
                for c in colliders.iter_mut().filter(|c| c.link == b) {
                    c.frp = Some(frps.len());
                }
                frps.push(Frp {
                    name,
                    link: b,
                    touches: Vec::new(),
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
        root,
        root_rot0: model.bodies[root].pose.rotation,
        links,
        colliders,
        dofs,
        joints,
        items,
        frps,
        acc: Accel {
            link: acc_link,
            last_vel: Vector3::zeros(),
            value: [0.0; 3],
            skip: false,
        },
        tree,
    })
}

fn dof(ax: &JointAxis, axis: usize) -> Dof {
    let deg = |d: f64| f32r(d * (std::f64::consts::PI / 180.0));
    let (mut lo, mut hi) = (
        ax.low_stop_deg.map(deg).unwrap_or(f64::NEG_INFINITY),
        ax.high_stop_deg.map(deg).unwrap_or(f64::INFINITY),
    );
    if lo > hi {
        (lo, hi) = (f64::NEG_INFINITY, f64::INFINITY);
    }
    Dof {
        joint: usize::MAX,
        axis,
        lo,
        hi,
        max_speed: ax.max_speed.map(|v| f32r(v.abs())).unwrap_or(f64::INFINITY),
        frozen: false,
    }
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
        assert!(inertia(1.0, &Shape::Sphere { radius: 0.0 }).is_none());
    }

    #[test]
    fn surfaces_start_from_simsparks_default_handler() {
        let s = surface(None);
        assert_eq!(s.bounce, Some((0.8f32 as f64, 2.0)));
        assert_eq!(s.slip, None);
        let robot = spark_rsg::robot::Surface {
            bounce_mode: Some(false),
            soft_erp_mode: Some(true),
            soft_erp: Some(0.6),
            soft_cfm_mode: Some(true),
            soft_cfm: Some(1e-4),
            slip_mode: Some(true),
            slip: Some(5e-3),
            ..Default::default()
        };
        let s = surface(Some(&robot));
        assert_eq!(s.bounce, None);
        assert_eq!(s.soft_erp, Some(0.6f32 as f64));
        assert_eq!(s.slip, Some(5e-3f32 as f64));
    }

    #[test]
    fn a_model_that_is_not_one_tree_is_rejected() {
        let mut d = Dynamics::default();
        let empty = PhysicsView::default();
        assert!(matches!(
            build_robot(&mut d, &empty, None),
            Err(WorldError::InvalidModel(_))
        ));
        let mut nao =
            spark_rsg::load_robot(&spark_rsg::SearchPath::new(), spark_rsg::NAO, &[]).unwrap();
        nao.joints.remove(0); // the neck: head and neck are cut off the torso
        assert!(matches!(
            build_robot(&mut d, &nao, None),
            Err(WorldError::InvalidModel(_))
        ));
    }
}
