//! The benchmark message: a type-0 Nao's perception on a vision cycle, shared by the criterion
//! bench and the instruction-count driver (`examples/perception_instructions.rs`).

use smol_str::SmolStr;
use spark_protocol::PlayMode;
use spark_protocol::agent::{
    ForceResistance, GameState, HingeJoint, Percept, Perception, Polar, Seen, SeenPlayer,
    Vector3Sensor, Vision,
};

const JOINTS: [&str; 22] = [
    "hj1", "hj2", "raj1", "raj2", "raj3", "raj4", "laj1", "laj2", "laj3", "laj4", "rlj1", "rlj2",
    "rlj3", "rlj4", "rlj5", "rlj6", "llj1", "llj2", "llj3", "llj4", "llj5", "llj6",
];

fn pol(i: usize) -> Polar {
    Polar {
        distance: 1.5 + i as f64 * 1.37,
        horizontal: -55.0 + i as f64 * 9.11,
        vertical: -30.0 + i as f64 * 2.53,
    }
}

/// A type-0 Nao's perception on a vision cycle, laid out in SimSpark's order.
pub fn full_perception() -> Perception {
    let mut seen: Vec<Seen> = ["G1R", "G2R", "F1R", "F2R", "B"]
        .iter()
        .enumerate()
        .map(|(i, n)| Seen::Object {
            name: SmolStr::new(n),
            pol: pol(i),
        })
        .collect();
    for id in 1..=2 {
        seen.push(Seen::Player(SeenPlayer {
            team: SmolStr::new("RefRight"),
            id,
            parts: ["head", "rlowerarm", "llowerarm", "rfoot", "lfoot"]
                .iter()
                .enumerate()
                .map(|(i, p)| (SmolStr::new(p), pol(i + id as usize)))
                .collect(),
        }));
    }
    for i in 0..8 {
        seen.push(Seen::Line(pol(i), pol(i + 3)));
    }
    let mut percepts = vec![
        Percept::Time(680.02),
        Percept::GameState(GameState {
            score_left: Some(0),
            score_right: Some(0),
            time: Some(12.4),
            play_mode: Some(PlayMode::PlayOn),
            ..GameState::default()
        }),
        Percept::Gyro(Vector3Sensor {
            name: "torso".into(),
            value: [91.54, 7.88, -2.84],
        }),
        Percept::Accelerometer(Vector3Sensor {
            name: "torso".into(),
            value: [0.27, -0.74, 8.5],
        }),
    ];
    for (i, j) in JOINTS.iter().enumerate() {
        percepts.push(Percept::HingeJoint(HingeJoint {
            name: SmolStr::new(j),
            angle: -60.0 + i as f64 * 5.37,
        }));
        if i == 1 {
            percepts.push(Percept::Vision(Vision {
                items: seen.clone(),
            }));
        }
        if *j == "rlj5" || *j == "llj5" {
            percepts.push(Percept::ForceResistance(ForceResistance {
                name: if *j == "rlj5" { "rf" } else { "lf" }.into(),
                point: [0.04, 0.08, -0.01],
                force: [-4.49, -8.34, 18.55],
            }));
        }
    }
    Perception { percepts }
}
