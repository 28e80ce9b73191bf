//! Standing: every robot type holds still for 10 s of simulated time with all joints commanded to
//! zero velocity, reads ACC ≈ (0, 0, 9.81) and carries its weight on both feet; percepts come in
//! SimSpark's order.
mod world_common;
use spark_server::world::{World, WorldConfig};
use world_common::*;

#[test]
fn every_type_stands_ten_seconds() {
    for t in 0..5 {
        let (mut w, id) = world_with(t);
        let start = w.torso_pose(id);
        let z0 = start.translation.vector.z;
        let mut worst_dz: f64 = 0.0;
        let mut worst_tilt: f64 = 0.0;
        for _ in 0..500 {
            w.step();
            let p = w.torso_pose(id);
            worst_dz = worst_dz.max((p.translation.vector.z - z0).abs());
            worst_tilt = worst_tilt.max(tilt_deg(&p));
        }
        eprintln!(
            "type {t}: start z {z0:.4}, max |dz| {worst_dz:.5} m, max tilt {worst_tilt:.3} deg"
        );
        assert!(
            worst_dz < 0.01,
            "type {t}: torso height drifted {worst_dz} m"
        );
        assert!(worst_tilt < 5.0, "type {t}: tilted {worst_tilt} deg");
    }
}

#[test]
fn standing_robot_reads_gravity_and_its_weight() {
    for t in [0, 4] {
        let model = nao(t);
        let weight = model.total_mass() * 9.81;
        let (mut w, id) = world_with(t);
        for _ in 0..50 {
            w.step();
        }
        let s = w.sense(id);
        let a = acc(&s.percepts).expect("ACC");
        assert!(a[0].abs() < 0.05 && a[1].abs() < 0.05, "ACC {a:?}");
        assert!((a[2] - 9.81).abs() < 0.05, "ACC {a:?}");
        let feet: &[&str] = if t == 4 {
            &["rf", "lf", "rf1", "lf1"]
        } else {
            &["rf", "lf"]
        };
        let mut total = [0.0; 3];
        for f in ["rf", "lf"] {
            assert!(frp(&s.percepts, f).is_some(), "type {t}: no FRP {f}");
        }
        for f in feet {
            if let Some(v) = frp(&s.percepts, f) {
                for (t, x) in total.iter_mut().zip(v) {
                    *t += x;
                }
            }
        }
        eprintln!("type {t}: FRP total {total:?}, m g = {weight:.3}");
        assert!(
            (total[2] - weight).abs() < 0.02 * weight,
            "type {t}: FRP total {total:?} vs {weight}"
        );
    }
}

#[test]
fn percepts_follow_simspark_pre_order() {
    let (mut w, id) = world_with(0);
    w.step();
    let s = w.sense(id);
    let mut want: Vec<String> = ["GYR", "ACC", "hj1", "hj2"].map(String::from).to_vec();
    for side in ["r", "l"] {
        want.extend((1..=4).map(|i| format!("{side}aj{i}")));
    }
    for side in ["r", "l"] {
        want.extend((1..=5).map(|i| format!("{side}lj{i}")));
        want.push(format!("FRP {side}f"));
        want.push(format!("{side}lj6"));
    }
    assert_eq!(order(&s.percepts), want);
    assert_eq!(s.vision_slot, 4, "See belongs after hj2");

    let (mut w, id) = world_with(4);
    w.step();
    let got = order(&w.sense(id).percepts);
    let hj = got.iter().filter(|n| n.contains('j')).count();
    assert_eq!(hj, 24);
    let i = |n: &str| got.iter().position(|g| g == n).unwrap();
    assert!(i("rlj6") < i("FRP rf1") && i("FRP rf1") < i("rlj7") && i("rlj7") < i("llj1"));
    assert!(i("llj6") < i("FRP lf1") && i("FRP lf1") < i("llj7"));
}

/// The server's start-up sequence for a full scene: robot `k` is built at its spawn spot
/// (0.8 k, -1), stepped once there, then `place_standing` at its init slot (-14.2, 9.2 - 1.2 k)
/// facing +x and stepped once before the next one is built. Returns per robot the worst tilt
/// (degrees) and the worst torso height change since its placement (m), over the start-up and
/// `cycles` more cycles.
fn scene_startup(types: &[u32], cycles: usize) -> Vec<(f64, f64)> {
    let mut w = World::new(WorldConfig::default());
    let mut robots = Vec::new();
    let mut worst: Vec<(f64, f64)> = Vec::new();
    let track = |w: &World, robots: &[(_, f64)], worst: &mut [(f64, f64)]| {
        for (&(r, z0), (tilt, dz)) in robots.iter().zip(worst.iter_mut()) {
            let p = w.torso_pose(r);
            *tilt = tilt.max(tilt_deg(&p));
            *dz = dz.max((p.translation.vector.z - z0).abs());
        }
    };
    for (k, &t) in types.iter().enumerate() {
        let id = w
            .spawn_robot(&nao(t), 0.8 * k as f64, -1.0, 0.0)
            .expect("spawn");
        w.step();
        w.place_standing(id, -14.2, 9.2 - 1.2 * k as f64, -90.0);
        robots.push((id, w.torso_pose(id).translation.vector.z));
        worst.push((0.0, 0.0));
        w.step();
        track(&w, &robots, &mut worst);
    }
    for _ in 0..cycles {
        w.step();
        track(&w, &robots, &mut worst);
    }
    worst
}

/// A robot placed after it has been stepped somewhere else must stand as if it had been built
/// in place. (The bug: its non-root colliders stayed behind for one step, and the ground
/// contacts at the old spot tipped a type-4 robot by 7.6° in the server's start-up.)
#[test]
fn a_scene_built_in_any_order_stands() {
    for types in [[0, 1, 2, 3, 4], [4, 3, 2, 1, 0]] {
        let worst = scene_startup(&types, 50);
        eprintln!("scene {types:?}: worst (tilt deg, |dz| m) per robot {worst:.4?}");
        for (t, (tilt, dz)) in types.iter().zip(&worst) {
            assert!(
                *tilt < 0.5,
                "scene {types:?}: type {t} tilted {tilt:.2} deg"
            );
            assert!(
                *dz < 0.002,
                "scene {types:?}: type {t} torso moved {dz:.4} m"
            );
        }
    }
}
