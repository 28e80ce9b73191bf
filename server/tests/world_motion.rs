//! Motors, limits, signs, placement, errors and determinism of the world.
mod world_common;
use nalgebra::Vector3;
use spark_server::world::{World, WorldConfig, WorldError};
use world_common::*;

/// Drives both joints `eff` (without the side letter) at `v` rad/s for `n` cycles, then holds,
/// and returns the torso height and tilt after 5 s.
fn drive_both(eff: &str, v: f64, n: usize) -> (f64, f64) {
    let (mut w, id) = world_with(0);
    for i in 0..250 {
        let c = if i < n { v } else { 0.0 };
        w.set_hinge_velocity(id, &format!("r{eff}"), c).unwrap();
        w.set_hinge_velocity(id, &format!("l{eff}"), c).unwrap();
        w.step();
    }
    let p = w.torso_pose(id);
    (p.translation.vector.z, tilt_deg(&p))
}

#[test]
fn driven_legs_make_the_robot_fall() {
    // Toes up (lj5 > 0) at 1.5 rad/s for 0.6 s: the robot tips over backwards.
    let (z, tilt) = drive_both("le5", 1.5, 30);
    eprintln!("ankles driven: torso z {z:.3}, tilt {tilt:.1}");
    assert!(z < 0.2, "robot did not fall: torso at {z}");
    // Hips flexed (lj3 > 0) 0.9 rad: the torso bends forward over the legs.
    let (z, tilt) = drive_both("le3", 1.5, 30);
    eprintln!("hips driven: torso z {z:.3}, tilt {tilt:.1}");
    assert!(
        tilt > 45.0 && z < 0.36,
        "hips did not bend the robot: z {z}, tilt {tilt}"
    );
}

#[test]
fn one_cycle_head_command_shows_in_the_next_sense() {
    let (mut w, id) = world_with(0);
    w.step();
    let before = hj(&w.sense(id).percepts, "hj1").unwrap();
    w.set_hinge_velocity(id, "he1", 2.0).unwrap();
    w.step();
    let after = hj(&w.sense(id).percepts, "hj1").unwrap();
    w.set_hinge_velocity(id, "he1", 0.0).unwrap();
    w.step();
    let held = hj(&w.sense(id).percepts, "hj1").unwrap();
    eprintln!("hj1 {before:.3} -> {after:.3} -> {held:.3}");
    // 2 rad/s for 0.02 s = 2.29 degrees.
    assert!(
        (after - before - 2.29).abs() < 0.3,
        "hj1 moved {}",
        after - before
    );
    assert!((held - after).abs() < 0.3);
}

/// ODE's stops: the limit row only exists once a joint is at or past its stop, so a joint
/// driven into it overshoots by up to one step's travel, and SimSpark's stop bounce 1 sends
/// it back at the speed it came (then the motor drives it in again).
#[test]
fn velocities_are_clamped_and_stops_hold() {
    let (mut w, id) = world_with(0);
    w.set_hinge_velocity(id, "he2", 100.0).unwrap();
    w.step();
    let a1 = hj(&w.sense(id).percepts, "hj2").unwrap();
    // Max speed 6.1395 rad/s: at most 7.04 degrees per cycle.
    assert!(a1 <= 7.04 && a1 > 6.9, "hj2 after one cycle {a1}");
    let (mut lo, mut hi): (f64, f64) = (90.0, 0.0);
    for i in 0..50 {
        w.step();
        let a = hj(&w.sense(id).percepts, "hj2").unwrap();
        if i > 10 {
            lo = lo.min(a);
            hi = hi.max(a);
        }
    }
    eprintln!("hj2 held at the stop within [{lo:.3}, {hi:.3}] (stop 45)");
    assert!(
        hi <= 45.0 + 7.04 && lo >= 45.0 - 7.04,
        "hj2 left its stop: [{lo}, {hi}]"
    );
    assert!(hi > 45.0, "the joint reaches its stop: {hi}");
}

/// Drives the head into its stop and returns the angle two steps after a reverse command
/// given while the joint is past the stop.
fn reverse_at_the_stop(guard: bool) -> f64 {
    let mut w = World::new(WorldConfig {
        range_guard: guard,
        ..WorldConfig::default()
    });
    w.place_ball([0.0, 8.0, spark_server::world::BALL_RADIUS]);
    let id = w.spawn_robot(&nao(0), 0.0, 0.0, 0.0).unwrap();
    w.set_hinge_velocity(id, "he2", 6.0).unwrap();
    for _ in 0..200 {
        w.step();
        if hj(&w.sense(id).percepts, "hj2").unwrap() >= 45.0 {
            break;
        }
    }
    assert!(hj(&w.sense(id).percepts, "hj2").unwrap() >= 45.0);
    w.set_hinge_velocity(id, "he2", -6.0).unwrap();
    w.step();
    w.step();
    hj(&w.sense(id).percepts, "hj2").unwrap()
}

#[test]
fn range_guard_keeps_the_old_velocity_at_a_stop() {
    // At the stop a new command is ignored (SimSpark 0.7.3): the stop's bounce sends the joint
    // back once, then the old command drives it in again.
    let a = reverse_at_the_stop(true);
    assert!(a > 44.0, "guarded command moved the joint to {a}");
    // Without the guard the reverse command takes over.
    let b = reverse_at_the_stop(false);
    assert!(b < 40.0, "unguarded command ignored: {b}");
}

#[test]
fn squat_placement_puts_the_soles_on_the_ground() {
    for t in 0..5 {
        let (mut w, id) = world_with(t);
        let squat = [
            ("rlj3", 0.7),
            ("llj3", 0.7),
            ("rle4", -1.4),
            ("lle4", -1.4),
            ("rlj5", 0.7),
            ("llj5", 0.7),
        ];
        w.set_joint_angles(id, &squat, true).unwrap();
        let low = w.lowest_point(id).unwrap();
        // Seated in the ground's 1 mm surface layer, where the contact holds without pushing.
        assert!(
            (low + 0.001).abs() < 1e-6,
            "type {t}: lowest point at {low}"
        );
        let s = w.sense(id);
        assert!((hj(&s.percepts, "rlj4").unwrap() + 1.4f64.to_degrees()).abs() < 0.01);
        let z = w.torso_pose(id).translation.vector.z;
        w.place_standing(id, 1.0, 2.0, 90.0);
        assert!((w.lowest_point(id).unwrap() + 0.001).abs() < 1e-6);
        assert!((w.torso_pose(id).translation.vector.z - z).abs() < 1e-4);
        for _ in 0..50 {
            w.step();
        }
        let p = w.torso_pose(id);
        assert!(
            tilt_deg(&p) < 5.0 && (p.translation.vector.z - z).abs() < 0.01,
            "type {t} squat fell"
        );
    }
}

#[test]
fn a_full_pose_sets_the_torso_orientation_then_seats_the_robot() {
    let (mut w, id) = world_with(0);
    // Hips bent 0.3 rad with the torso pitched 0.3 rad back: the legs hang vertical again.
    let q = nalgebra::UnitQuaternion::from_euler_angles(-0.3, 0.0, 0.2);
    w.set_pose(id, &[("rlj3", 0.3), ("llj3", 0.3)], true, Some(q))
        .unwrap();
    let p = w.torso_pose(id);
    assert!(p.rotation.angle_to(&q) < 1e-4, "{:?}", p.rotation);
    assert!((w.lowest_point(id).unwrap() + 0.001).abs() < 1e-6);
    let thigh = w.body_pose(id, "rthigh").unwrap().rotation * -Vector3::z();
    assert!(thigh.z < -0.99, "thigh axis {thigh:?}");
    // Without an orientation the torso keeps the one it has.
    w.set_pose(id, &[("rlj3", 0.0)], true, None).unwrap();
    assert!(w.torso_pose(id).rotation.angle_to(&q) < 1e-4);
}

#[test]
fn joint_signs_match_simspark() {
    let (mut w, id) = world_with(0);
    let dir = |w: &World, part: &str, local: Vector3<f64>| {
        w.body_pose(id, part).unwrap().rotation * local
    };
    w.set_joint_angles(id, &[("hj2", 0.5)], true).unwrap();
    assert!(
        dir(&w, "head", Vector3::y()).z > 0.3,
        "hj2 > 0 must look up"
    );
    w.set_joint_angles(id, &[("hj2", 0.0), ("rlj3", 0.5)], false)
        .unwrap();
    assert!(
        dir(&w, "rthigh", -Vector3::z()).y > 0.3,
        "lj3 > 0 must swing the thigh forward"
    );
    w.set_joint_angles(id, &[("rlj3", 0.0), ("raj1", 0.5), ("laj1", 0.5)], false)
        .unwrap();
    assert!(
        dir(&w, "rupperarm", Vector3::y()).z > 0.3,
        "aj1 > 0 must raise the arm"
    );
    assert!(
        dir(&w, "lupperarm", Vector3::y()).z > 0.3,
        "aj1 > 0 must raise the arm"
    );
    w.set_joint_angles(id, &[("raj1", 0.0), ("laj1", 0.0), ("rlj4", -0.5)], false)
        .unwrap();
    assert!(
        dir(&w, "rshank", -Vector3::z()).y < -0.3,
        "lj4 < 0 must swing the shank back"
    );
}

#[test]
fn bad_input_is_rejected() {
    let (mut w, id) = world_with(0);
    assert!(matches!(
        w.set_hinge_velocity(id, "nope", 1.0),
        Err(WorldError::UnknownEffector(_))
    ));
    assert!(matches!(
        w.set_hinge_velocity(id, "he1", f64::NAN),
        Err(WorldError::NonFinite { .. })
    ));
    assert!(matches!(
        w.set_hinge_velocity(id, "he1", f64::INFINITY),
        Err(WorldError::NonFinite { .. })
    ));
    assert!(matches!(
        w.set_universal_velocity(id, "he1", [0.0, 0.0]),
        Err(WorldError::WrongJointKind { .. })
    ));
    assert!(matches!(
        w.set_joint_angles(id, &[("hj1", f64::NAN)], true),
        Err(WorldError::NonFinite { .. })
    ));
    assert!(matches!(
        w.set_joint_angles(id, &[("xx", 0.0)], true),
        Err(WorldError::UnknownJoint(_))
    ));
    let ghost = spark_server::world::RobotId(999);
    assert!(matches!(
        w.set_hinge_velocity(ghost, "he1", 1.0),
        Err(WorldError::UnknownRobot(_))
    ));
    w.place_standing(id, f64::NAN, 0.0, 0.0);
    w.move_torso(id, [0.0, f64::INFINITY, 0.0], 0.0);
    w.translate_torso(ghost, [0.0; 3]);
    assert!(w.sense(ghost).percepts.is_empty());
    assert!(
        w.torso_pose(id)
            .translation
            .vector
            .iter()
            .all(|v| v.is_finite())
    );
    w.remove_robot(id);
    w.remove_robot(id);
    assert_eq!(w.robots().count(), 0);
    w.step();
}

/// Runs `n` cycles of sine commands on every joint of two robots and returns every percept's
/// Debug text (shortest round-trip floats, so equal text = equal bits).
fn sine_run(n: usize) -> Vec<String> {
    let mut w = World::new(WorldConfig::default());
    let model = nao(4);
    let a = w.spawn_robot(&model, 0.0, 0.0, 0.0).unwrap();
    let b = w.spawn_robot(&nao(0), 0.3, 0.0, 180.0).unwrap();
    let effectors: Vec<String> = model
        .joints
        .iter()
        .filter_map(|j| j.effector.clone())
        .collect();
    let mut out = Vec::new();
    for i in 0..n {
        for (k, e) in effectors.iter().enumerate() {
            let v = (i as f64 * 0.1 + k as f64).sin();
            w.set_hinge_velocity(a, e, v).unwrap();
            let _ = w.set_hinge_velocity(b, e, -v);
        }
        w.step();
        out.push(format!("{:?}{:?}", w.sense(a), w.sense(b)));
    }
    out
}

#[test]
fn same_commands_give_bit_identical_percepts() {
    let one = sine_run(150);
    let two = sine_run(150);
    assert_eq!(one.len(), two.len());
    for (i, (x, y)) in one.iter().zip(&two).enumerate() {
        assert_eq!(x, y, "runs differ at cycle {i}");
    }
}

#[test]
fn robots_do_not_self_collide_but_collide_with_each_other() {
    let mut w = World::new(WorldConfig::default());
    let a = w.spawn_robot(&nao(0), 0.0, 0.0, 0.0).unwrap();
    let b = w.spawn_robot(&nao(0), 0.0, 0.0, 0.0).unwrap();
    // Two robots spawned in the same place push each other apart.
    for _ in 0..25 {
        w.step();
    }
    let d = (w.torso_pose(a).translation.vector - w.torso_pose(b).translation.vector).norm();
    assert!(d > 0.05, "robots overlap: {d}");
    // Arms folded into the torso do not explode the robot (no self-collision).
    let (mut w, id) = world_with(0);
    w.set_joint_angles(id, &[("rlj3", 1.7), ("llj3", 1.7)], false)
        .unwrap();
    w.step();
    assert!(w.torso_pose(id).translation.vector.norm() < 1.0);
}
