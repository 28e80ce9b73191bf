//! Generic model handling: a universal joint (none on the Nao, so one is made by turning the
//! neck into one) and FRP contact points.
mod world_common;
use spark_protocol::agent::Percept;
use spark_rsg::robot::{JointAxis, JointKind};
use spark_server::world::{World, WorldConfig, WorldError};
use world_common::*;

#[test]
fn a_universal_joint_moves_on_both_axes() {
    let mut model = nao(0);
    let neck = model
        .joints
        .iter_mut()
        .find(|j| j.perceptor.as_deref() == Some("hj1"))
        .unwrap();
    neck.kind = JointKind::Universal;
    let mut second: JointAxis = neck.axes[0].clone();
    second.direction = Some(nalgebra::Vector3::x());
    second.low_stop_deg = Some(-30.0);
    second.high_stop_deg = Some(30.0);
    neck.axes.push(second);
    let mut w = World::new(WorldConfig::default());
    let id = w.spawn_robot(&model, 0.0, 0.0, 0.0).unwrap();
    assert!(matches!(
        w.set_hinge_velocity(id, "he1", 1.0),
        Err(WorldError::WrongJointKind { .. })
    ));
    w.set_universal_velocity(id, "he1", [1.0, -0.5]).unwrap();
    w.step();
    w.set_universal_velocity(id, "he1", [0.0, 0.0]).unwrap();
    w.step();
    let uj = w
        .sense(id)
        .percepts
        .iter()
        .find_map(|p| match p {
            Percept::UniversalJoint(u) if u.name == "hj1" => Some((u.angle1, u.angle2)),
            _ => None,
        })
        .expect("UJ hj1");
    eprintln!("UJ hj1 {uj:?}");
    assert!(
        (uj.0 - 1.146).abs() < 0.2 && (uj.1 + 0.573).abs() < 0.2,
        "{uj:?}"
    );
    w.set_joint_angles(id, &[("hj1", 0.2), ("hj1:2", 0.1)], true)
        .unwrap();
    for _ in 0..100 {
        w.step();
    }
    assert!(tilt_deg(&w.torso_pose(id)) < 5.0);
}

#[test]
fn frp_contact_point_lies_on_the_sole() {
    let (mut w, id) = world_with(0);
    for _ in 0..25 {
        w.step();
    }
    for p in w.sense(id).percepts {
        if let Percept::ForceResistance(f) = p {
            let c = f.point;
            eprintln!("FRP {} c {c:?} f {:?}", f.name, f.force);
            assert!(c[0].abs() < 0.04 && c[1].abs() < 0.08, "{c:?}");
            assert!(
                (c[2] + 0.01).abs() < 0.002,
                "contact not at the sole: {c:?}"
            );
            assert!(f.force[2] > 15.0);
        }
    }
}
