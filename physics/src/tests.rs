//! The dynamics against physics that has a known answer, and the tree solver against the
//! dense reference.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

use super::*;

fn boxy(m: f64, size: [f64; 3]) -> MassProps {
    let [x, y, z] = size;
    MassProps::diagonal(
        m,
        Vector3::new(
            m * (y * y + z * z) / 12.0,
            m * (x * x + z * z) / 12.0,
            m * (x * x + y * y) / 12.0,
        ),
    )
}

fn at(x: f64, y: f64, z: f64) -> Isometry3<f64> {
    Isometry3::from_parts(Translation3::new(x, y, z), UnitQuaternion::identity())
}

fn motor(fmax: f64, vel: f64) -> LimitMotor {
    let mut l = LimitMotor::new(0.2, 1e-5);
    l.fmax = fmax;
    l.vel = vel;
    l.normal_cfm = 1e-8;
    l
}

fn no_sleep() -> Params {
    Params {
        auto_disable: None,
        ..Params::default()
    }
}

/// A chain of `n` boxes hanging from the world by hinges about x, each with a motor.
fn chain(n: usize, fmax: f64) -> (Dynamics, Vec<usize>, Vec<usize>) {
    let mut d = Dynamics::new(no_sleep());
    let mut bodies = Vec::new();
    let mut joints = Vec::new();
    for i in 0..n {
        let z = 1.0 - 0.1 * i as f64 - 0.05;
        let b = d.add_body(
            Body::new(
                &at(0.0, 0.0, z),
                boxy(0.2 + 0.05 * i as f64, [0.03, 0.04, 0.1]),
            )
            .unwrap(),
        );
        let parent = bodies.last().copied();
        let anchor = Vector3::new(0.0, 0.0, z + 0.05);
        let axis = if i % 2 == 0 {
            Vector3::x()
        } else {
            Vector3::y()
        };
        let j = Joint::hinge(d.bodies(), b, parent, &anchor, &axis, motor(fmax, 0.0));
        joints.push(d.add_joint(j));
        bodies.push(b);
    }
    (d, bodies, joints)
}

#[test]
fn a_free_body_falls_with_gravity() {
    let mut d = Dynamics::new(no_sleep());
    let b = d.add_body(Body::new(&at(0.0, 0.0, 10.0), boxy(1.0, [0.1, 0.1, 0.1])).unwrap());
    for _ in 0..50 {
        d.step(0.02, &[]);
    }
    // Semi-implicit Euler: z = z0 − g h² n(n+1)/2.
    let z = d.body(b).pos.z;
    let expect = 10.0 - 9.81 * 0.02 * 0.02 * 50.0 * 51.0 / 2.0;
    assert!((z - expect).abs() < 1e-9, "{z} vs {expect}");
    assert!((d.body(b).lin_vel.z + 9.81).abs() < 1e-9);
}

#[test]
fn a_motor_reaches_its_velocity_in_one_step_when_its_force_suffices() {
    let (mut d, _, joints) = chain(3, 10.0);
    for &j in &joints {
        d.joint_mut(j).limots_mut()[0].vel = 2.0;
    }
    // The motor rows hold the relative velocity about the axes where they were at the start
    // of the step.
    let axes: Vec<Vector3<f64>> = joints
        .iter()
        .map(|&j| d.joint(j).world_axes(d.bodies())[0].unwrap())
        .collect();
    d.step(0.02, &[]);
    for (&j, ax) in joints.iter().zip(&axes) {
        let joint = d.joint(j);
        let mut w = d.body(joint.b1).ang_vel;
        if let Some(b) = joint.b2 {
            w -= d.body(b).ang_vel;
        }
        let rate = w.dot(ax);
        // The motor row's CFM 1e-8 leaves a residual of cfm·λ, far below 1e-4.
        assert!((rate - 2.0).abs() < 1e-4, "joint {j} rate {rate}");
    }
    // A weak motor saturates: the row's force sits at FMax and the joint lags.
    let (mut d, _, joints) = chain(3, 0.01);
    for &j in &joints {
        d.joint_mut(j).limots_mut()[0].vel = 2.0;
    }
    d.step(0.02, &[]);
    let rate = d.joint_rate(joints[0], 0);
    assert!(
        rate < 1.9,
        "a 0.01 N·m motor cannot reach 2 rad/s in a step: {rate}"
    );
}

#[test]
fn a_held_chain_stays_still_and_a_limp_one_swings() {
    let (mut d, bodies, joints) = chain(4, 10.0);
    // Tilt the chain a little so gravity has a lever.
    for &b in &bodies {
        let p = d.body(b).pos;
        let rot = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), 0.3);
        let pivot = Vector3::new(0.0, 0.0, 1.0);
        let np = pivot + rot * (p - pivot);
        d.body_mut(b)
            .set_pose(&Isometry3::from_parts(Translation3::from(np), rot));
    }
    let (mut limp, lb, _) = chain(4, 0.0);
    for (&b, &src) in lb.iter().zip(&bodies) {
        let pose = d.body(src).pose();
        limp.body_mut(b).set_pose(&pose);
    }
    let a0 = d.joint_angle(joints[0], 0);
    let mut moved: f64 = 0.0;
    for _ in 0..100 {
        d.step(0.02, &[]);
        limp.step(0.02, &[]);
        moved = moved.max((limp.body(lb[3]).pos - d.body(bodies[3]).pos).norm());
    }
    let a1 = d.joint_angle(joints[0], 0);
    assert!((a1 - a0).abs() < 1e-3, "held joint moved from {a0} to {a1}");
    assert!(moved > 0.1, "a limp chain swings: {moved}");
}

#[test]
fn a_box_rests_on_the_ground_with_its_weight_on_the_contacts() {
    let mut d = Dynamics::new(no_sleep());
    let m = 2.0;
    let b = d.add_body(Body::new(&at(0.0, 0.0, 0.05), boxy(m, [0.2, 0.2, 0.1])).unwrap());
    let surface = Surface {
        soft_erp: Some(0.4),
        soft_cfm: Some(1e-4),
        slip: Some(5e-3),
        ..Surface::default()
    };
    let mut contacts = Vec::new();
    for _ in 0..100 {
        let body = d.body(b);
        contacts.clear();
        for (x, y) in [(-0.1, -0.1), (0.1, -0.1), (-0.1, 0.1), (0.1, 0.1)] {
            let p = body.to_world(&Vector3::new(x, y, -0.05));
            if p.z < 0.0 {
                contacts.push(Contact {
                    pos: p,
                    normal: Vector3::z(),
                    depth: -p.z,
                    b1: b,
                    b2: None,
                    surface,
                });
            }
        }
        d.step(0.02, &contacts);
    }
    let total: f64 = (0..contacts.len()).map(|i| d.contact_force(i).z).sum();
    assert!((total - m * 9.81).abs() < 1e-3, "contacts carry {total} N");
    let z = d.body(b).pos.z;
    // Resting just inside the surface layer (1 mm) plus the soft contact's give.
    assert!(z < 0.05 && z > 0.0485, "{z}");
    assert!(d.body(b).lin_vel.norm() < 1e-6);
}

#[test]
fn the_tree_solver_agrees_with_the_dense_reference() {
    // A branched tree of bodies (a chain with a side branch) with motors that saturate,
    // at stops and moving, and two ground contacts on one body: everything the tree solver
    // handles, compared step by step with the dense solve.
    let build = || {
        let (mut d, bodies, joints) = chain(5, 0.8);
        let side = d.add_body(Body::new(&at(0.1, 0.0, 0.8), boxy(0.3, [0.1, 0.05, 0.05])).unwrap());
        let mut l = motor(0.5, -3.0);
        l.lo_stop = -0.2;
        l.hi_stop = 0.2;
        l.stop_erp = 0.8;
        l.stop_cfm = 1e-8;
        l.bounce = 1.0;
        l.fudge = 1e-5;
        let j = Joint::hinge(
            d.bodies(),
            side,
            Some(bodies[1]),
            &Vector3::new(0.05, 0.0, 0.8),
            &Vector3::z(),
            l,
        );
        d.add_joint(j);
        for (i, &j) in joints.iter().enumerate() {
            d.joint_mut(j).limots_mut()[0].vel = [4.0, -6.0, 2.0, 6.0, -1.0][i];
        }
        (d, bodies)
    };
    let (mut tree, tb) = build();
    let (mut dense, db) = build();
    dense.force_dense(true);
    let surface = Surface {
        soft_erp: Some(0.4),
        soft_cfm: Some(1e-4),
        slip: Some(5e-3),
        ..Surface::default()
    };
    for step in 0..60 {
        let contacts = |d: &Dynamics, b: usize| {
            let body = d.body(b);
            [
                Vector3::new(0.0, 0.02, -0.05),
                Vector3::new(0.0, -0.02, -0.05),
            ]
            .iter()
            .map(|p| {
                let w = body.to_world(p);
                Contact {
                    pos: w,
                    normal: Vector3::z(),
                    depth: (0.52 - w.z).max(0.0),
                    b1: b,
                    b2: None,
                    surface,
                }
            })
            .filter(|c| c.depth > 0.0)
            .collect::<Vec<_>>()
        };
        let ct = contacts(&tree, tb[4]);
        let cd = contacts(&dense, db[4]);
        tree.step(0.02, &ct);
        dense.step(0.02, &cd);
        assert_eq!(
            tree.stats().dense_islands,
            0,
            "step {step}: the tree solver ran"
        );
        assert!(tree.stats().unconverged == 0 && dense.stats().unconverged == 0);
        for (&a, &b) in tb.iter().zip(&db) {
            let (x, y) = (tree.body(a), dense.body(b));
            let dv = (x.lin_vel - y.lin_vel).norm() + (x.ang_vel - y.ang_vel).norm();
            assert!(dv < 1e-7, "step {step}: velocities differ by {dv}");
        }
    }
}

#[test]
fn a_still_body_on_the_ground_falls_asleep_and_a_push_wakes_it() {
    let mut d = Dynamics::new(Params::default());
    let b = d.add_body(Body::new(&at(0.0, 0.0, 0.0499), boxy(1.0, [0.1, 0.1, 0.1])).unwrap());
    let contact = |d: &Dynamics| Contact {
        pos: d.body(b).pos - Vector3::new(0.0, 0.0, 0.05),
        normal: Vector3::z(),
        depth: (0.05 - d.body(b).pos.z).max(0.0),
        b1: b,
        b2: None,
        surface: Surface {
            soft_erp: Some(0.4),
            soft_cfm: Some(1e-4),
            ..Surface::default()
        },
    };
    for _ in 0..40 {
        let c = contact(&d);
        d.step(0.02, &[c]);
    }
    assert!(!d.body(b).enabled, "resting body disabled");
    d.enable(b);
    d.body_mut(b).lin_vel = Vector3::new(1.0, 0.0, 0.0);
    let c = contact(&d);
    d.step(0.02, &[c]);
    assert!(d.body(b).enabled);
}

#[test]
fn loops_are_cut_and_coupled_back_as_the_dense_solve_has_them() {
    // Two hanging chains pressed together at two body pairs: the island's graph has a loop,
    // which the tree solver cuts and couples back by a Schur complement.
    let build = || {
        let (mut d, a, ja) = chain(5, 0.6);
        let mut b = Vec::new();
        for i in 0..5 {
            let z = 1.0 - 0.1 * i as f64 - 0.05;
            let body =
                d.add_body(Body::new(&at(0.05, 0.0, z), boxy(0.25, [0.03, 0.04, 0.1])).unwrap());
            let parent = b.last().copied();
            let axis = if i % 2 == 0 {
                Vector3::x()
            } else {
                Vector3::y()
            };
            let j = Joint::hinge(
                d.bodies(),
                body,
                parent,
                &Vector3::new(0.05, 0.0, z + 0.05),
                &axis,
                motor(0.6, 0.0),
            );
            let j = d.add_joint(j);
            d.joint_mut(j).limots_mut()[0].vel = [-3.0, 2.0, -4.0, 1.0, 5.0][i];
            b.push(body);
        }
        for (i, &j) in ja.iter().enumerate() {
            d.joint_mut(j).limots_mut()[0].vel = [3.0, -2.0, 4.0, -1.0, -5.0][i];
        }
        (d, a, b)
    };
    let surface = Surface {
        soft_erp: Some(0.6),
        soft_cfm: Some(1e-4),
        slip: Some(5e-3),
        ..Surface::default()
    };
    let contacts = |d: &Dynamics, a: &[usize], b: &[usize]| -> Vec<Contact> {
        [3, 4]
            .iter()
            .map(|&k| {
                let (pa, pb) = (d.body(a[k]).pos, d.body(b[k]).pos);
                Contact {
                    pos: (pa + pb) * 0.5,
                    normal: (pa - pb).try_normalize(1e-12).unwrap_or(-Vector3::x()),
                    depth: 0.002,
                    b1: a[k],
                    b2: Some(b[k]),
                    surface,
                }
            })
            .collect()
    };
    let (mut tree, ta, tb) = build();
    let (mut dense, da, db) = build();
    dense.force_dense(true);
    for step in 0..40 {
        let ct = contacts(&tree, &ta, &tb);
        let cd = contacts(&dense, &da, &db);
        tree.step(0.02, &ct);
        dense.step(0.02, &cd);
        assert_eq!(tree.stats().islands, 1, "one island");
        assert_eq!(
            tree.stats().dense_islands,
            0,
            "step {step}: solved by the tree"
        );
        assert_eq!(tree.stats().unconverged + dense.stats().unconverged, 0);
        for (&x, &y) in ta.iter().chain(&tb).zip(da.iter().chain(&db)) {
            let (x, y) = (tree.body(x), dense.body(y));
            let dv = (x.lin_vel - y.lin_vel).norm() + (x.ang_vel - y.ang_vel).norm();
            assert!(dv < 1e-7, "step {step}: velocities differ by {dv}");
        }
    }
}
