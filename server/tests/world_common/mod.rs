//! Helpers shared by the world tests.
#![allow(dead_code)]

use nalgebra::{Isometry3, Vector3};
use spark_protocol::agent::Percept;
use spark_server::world::{RobotId, World, WorldConfig};

/// The Nao of type `t`.
pub fn nao(t: u32) -> spark_rsg::PhysicsView {
    spark_rsg::load_robot(
        &spark_rsg::SearchPath::new(),
        spark_rsg::NAO_HETERO,
        &[t.to_string()],
    )
    .expect("nao model")
}

/// A world with one standing Nao of type `t` at the origin.
pub fn world_with(t: u32) -> (World, RobotId) {
    let mut w = World::new(WorldConfig::default());
    // The ball starts on the centre spot, where these robots stand: move it away.
    w.place_ball([0.0, 8.0, spark_server::world::BALL_RADIUS]);
    let id = w.spawn_robot(&nao(t), 0.0, 0.0, 0.0).expect("spawn");
    (w, id)
}

/// Angle between the torso's z axis and world z, degrees.
pub fn tilt_deg(pose: &Isometry3<f64>) -> f64 {
    let up = pose.rotation * Vector3::z();
    up.z.clamp(-1.0, 1.0).acos().to_degrees()
}

/// HJ angle by name, degrees.
pub fn hj(p: &[Percept], name: &str) -> Option<f64> {
    p.iter().find_map(|p| match p {
        Percept::HingeJoint(h) if h.name == name => Some(h.angle),
        _ => None,
    })
}

/// FRP force by name (foot frame).
pub fn frp(p: &[Percept], name: &str) -> Option<[f64; 3]> {
    p.iter().find_map(|p| match p {
        Percept::ForceResistance(f) if f.name == name => Some(f.force),
        _ => None,
    })
}

/// The ACC reading.
pub fn acc(p: &[Percept]) -> Option<[f64; 3]> {
    p.iter().find_map(|p| match p {
        Percept::Accelerometer(a) => Some(a.value),
        _ => None,
    })
}

/// Short names of the percepts in order (`GYR`, `ACC`, `hj1`, `FRP rf`, ...).
pub fn order(p: &[Percept]) -> Vec<String> {
    p.iter()
        .map(|p| match p {
            Percept::Gyro(_) => "GYR".to_string(),
            Percept::Accelerometer(_) => "ACC".to_string(),
            Percept::HingeJoint(h) => h.name.to_string(),
            Percept::UniversalJoint(u) => format!("UJ {}", u.name),
            Percept::ForceResistance(f) => format!("FRP {}", f.name),
            other => format!("{other:?}"),
        })
        .collect()
}
