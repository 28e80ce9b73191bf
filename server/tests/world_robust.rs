//! Abuse: robots built inside each other, thrown, driven by random full-speed commands and hit
//! by a fast ball never leave the world with a non-finite number.
mod world_common;
use spark_protocol::agent::Percept;
use spark_server::world::{Spawn, World, WorldConfig};
use world_common::*;

/// A tiny deterministic generator (the test needs no statistics, only variety).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn finite(p: &Percept) -> bool {
    match p {
        Percept::Gyro(s) | Percept::Accelerometer(s) => s.value.iter().all(|v| v.is_finite()),
        Percept::HingeJoint(h) => h.angle.is_finite(),
        Percept::ForceResistance(f) => f.point.iter().chain(&f.force).all(|v| v.is_finite()),
        _ => true,
    }
}

#[test]
fn abuse_never_leaves_a_non_finite_state() {
    // SimSpark's spawn builds every robot at the same spot in the air: they start inside
    // each other.
    let mut w = World::new(WorldConfig {
        spawn: Spawn::Simspark,
        ..WorldConfig::default()
    });
    let ids: Vec<_> = (0..4)
        .map(|t| w.spawn_robot(&nao(t), 0.0, 0.0, 0.0).unwrap())
        .collect();
    let effectors: Vec<String> = nao(0)
        .joints
        .iter()
        .filter_map(|j| j.effector.clone())
        .collect();
    let mut rng = Lcg(7);
    for cycle in 0..300 {
        for &id in &ids {
            for e in &effectors {
                let v = (rng.next() - 0.5) * 20.0;
                let _ = w.set_hinge_velocity(id, e, v);
            }
        }
        if cycle % 50 == 10 {
            w.set_ball(
                Some([0.0, 0.0, 0.3]),
                Some([100.0 * (rng.next() - 0.5), 30.0, 0.0]),
            );
            w.move_torso(ids[0], [0.0, 0.0, 0.2], 360.0 * rng.next());
        }
        w.step();
        for &id in &ids {
            let s = w.sense(id);
            assert!(
                s.percepts.iter().all(finite),
                "cycle {cycle}: {:?}",
                s.percepts
            );
            assert!(s.torso.translation.vector.iter().all(|v| v.is_finite()));
        }
        assert!(w.ball_position().coords.iter().all(|v| v.is_finite()));
    }
}
