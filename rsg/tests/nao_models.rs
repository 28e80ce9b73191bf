//! The project's own Nao files against SimSpark's, and facts of §4 checked directly.

mod common;

use common::{own_nao, reference_nao};
use spark_rsg::robot::{JointKind, SensorKind, Shape, robot_differences};

#[test]
fn own_model_equals_simspark_for_every_type() {
    for t in 0..=4 {
        let own = own_nao(t);
        let reference = reference_nao(t);
        assert!(own.warnings.is_empty(), "type {t}: {:?}", own.warnings);
        assert!(
            reference.warnings.is_empty(),
            "type {t}: {:?}",
            reference.warnings
        );
        let diffs = robot_differences(&own, &reference, 1e-6);
        assert!(diffs.is_empty(), "type {t}:\n{}", diffs.join("\n"));
    }
}

#[test]
fn nao_rsg_is_type_zero() {
    let std = spark_rsg::load_robot(&spark_rsg::SearchPath::new(), spark_rsg::NAO, &[]).unwrap();
    assert!(robot_differences(&std, &own_nao(0), 0.0).is_empty());
    assert_eq!(std.robot_type(), Some(0));
}

#[test]
fn type0_total_mass_and_sole_height() {
    let nao = own_nao(0);
    assert!(
        (nao.total_mass() - 4.607).abs() < 1e-3,
        "{}",
        nao.total_mass()
    );
    let torso_z = nao.body("body").unwrap().position().z;
    for foot in ["rfoot", "lfoot"] {
        let f = nao.body(foot).unwrap();
        let Some(Shape::Box { size }) = f.shape else {
            panic!("foot is a box")
        };
        let sole = f.position().z - size.z / 2.0;
        assert!(
            (sole - (torso_z - 0.385)).abs() < 1e-9,
            "{foot}: sole {sole}"
        );
    }
}

#[test]
fn hinge_counts_per_type() {
    for t in 0..=4 {
        let nao = own_nao(t);
        let hinges = nao
            .joints
            .iter()
            .filter(|j| j.kind == JointKind::Hinge)
            .count();
        assert_eq!(hinges, if t == 4 { 24 } else { 22 }, "type {t}");
        assert_eq!(nao.joints.len(), hinges);
    }
    let toe = own_nao(4);
    let j = toe.joint("rlj7").unwrap();
    assert_eq!(j.effector.as_deref(), Some("rle7"));
    assert_eq!(j.axes[0].low_stop_deg, Some(-1.0));
    assert_eq!(j.axes[0].high_stop_deg, Some(70.0));
    let torso = toe.body("body").unwrap().position();
    let a = j.anchor.unwrap() - torso;
    assert!(
        (a - nalgebra::Vector3::new(0.055, 0.0694823, -0.385)).norm() < 1e-6,
        "{a:?}"
    );
}

#[test]
fn type2_ankle_speeds_and_type3_hip_offset() {
    let t2 = own_nao(2);
    for s in ["r", "l"] {
        let lj5 = t2.joint(&format!("{s}lj5")).unwrap();
        let lj6 = t2.joint(&format!("{s}lj6")).unwrap();
        assert_eq!(lj5.axes[0].max_speed, Some(8.80667));
        assert_eq!(lj6.axes[0].max_speed, Some(3.47234));
    }
    let t3 = own_nao(3);
    let torso = t3.body("body").unwrap().position();
    let hip = t3.body("rhip1").unwrap().position() - torso;
    assert!((hip.x - 0.072954143).abs() < 1e-9);
    let lhip = t3.body("lhip1").unwrap().position() - torso;
    assert!((lhip.x + 0.072954143).abs() < 1e-9);
    // Derived table of §4.4: type 3 sole at -0.440737.
    let foot = t3.body("rfoot").unwrap().position() - torso;
    assert!((foot.z - 0.01 - -0.440737).abs() < 1e-6, "{foot:?}");
}

#[test]
fn sensors_colliders_and_names() {
    let nao = own_nao(0);
    let names: Vec<(String, Option<String>)> = nao
        .sensors
        .iter()
        .map(|s| (s.class.clone(), s.name.clone()))
        .collect();
    for (class, name) in [
        ("GyroRatePerceptor", Some("torso")),
        ("Accelerometer", Some("torso")),
        ("ForceResistancePerceptor", Some("rf")),
        ("ForceResistancePerceptor", Some("lf")),
        ("TimePerceptor", None),
        ("GameStatePerceptor", None),
        ("HearPerceptor", None),
        ("AgentState", Some("AgentState")),
        ("RestrictedVisionPerceptor", None),
    ] {
        assert!(
            names.contains(&(class.to_string(), name.map(str::to_string))),
            "missing {class} {name:?}"
        );
    }
    let vision = nao
        .sensors
        .iter()
        .find(|s| s.class == "RestrictedVisionPerceptor")
        .unwrap();
    assert_eq!(vision.part.as_deref(), Some("head"));
    let SensorKind::Vision(v) = &vision.kind else {
        panic!()
    };
    assert_eq!(v.view_cones, Some((120.0, 120.0)));
    assert_eq!(v.interval, Some(3.0));

    let thigh = nao
        .colliders
        .iter()
        .find(|c| c.name.as_deref() == Some("rThighCollider"))
        .unwrap();
    assert_eq!(thigh.not_collide_with, vec!["TorsoCollider".to_string()]);
    assert_eq!(thigh.freeze_effectors.len(), 6);
    assert_eq!(
        thigh.body.map(|b| nao.bodies[b].name.as_str()),
        Some("rthigh")
    );
    let s = &thigh.surfaces[0];
    assert_eq!(
        (s.soft_erp, s.soft_cfm, s.slip),
        (Some(0.6), Some(1e-4), Some(5e-3))
    );
    let foot = nao
        .colliders
        .iter()
        .find(|c| c.name.as_deref() == Some("lFootCollider"))
        .unwrap();
    assert_eq!(foot.surfaces[0].class, "TouchPerceptorHandler");

    let ids: Vec<_> = nao
        .object_states
        .iter()
        .filter_map(|o| o.id.as_deref())
        .collect();
    assert_eq!(ids, ["head", "rlowerarm", "llowerarm", "rfoot", "lfoot"]);
    for e in [
        "BeamEffector",
        "SayEffector",
        "AgentSyncEffector",
        "PassEffector",
        "StaticMeshInitEffector",
    ] {
        assert!(nao.effectors.iter().any(|x| x.class == e), "{e}");
    }
    assert!(
        nao.bodies
            .iter()
            .all(|b| b.drag.is_some_and(|d| d.linear == Some(0.01)))
    );
}
