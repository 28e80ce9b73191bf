//! JSON rendering of a [`PhysicsView`] for `spark-rsg dump`.

use serde::Serialize;

use crate::robot::{PhysicsView, SensorKind};

/// A body in the dump.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct BodyJson {
    /// Part name.
    pub name: String,
    /// Mass (kg).
    pub mass: Option<f64>,
    /// `box`, `sphere`, `capsule`, `cylinder`.
    pub shape: Option<&'static str>,
    /// Shape size (see [`crate::robot::Shape::size`]).
    pub size: Vec<f64>,
    /// World position.
    pub position: [f64; 3],
}

/// A joint in the dump.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct JointJson {
    /// Joint name (perceptor name unless the joint has its own).
    pub name: Option<String>,
    /// Perceptor name.
    pub perceptor: Option<String>,
    /// Effector name.
    pub effector: Option<String>,
    /// `hinge`, `universal`, ...
    pub kind: &'static str,
    /// Parent part name.
    pub parent: Option<String>,
    /// Child part name.
    pub child: Option<String>,
    /// World anchor.
    pub anchor: Option<[f64; 3]>,
    /// First axis (world).
    pub axis: Option<[f64; 3]>,
    /// Second axis for universal joints.
    pub axis2: Option<[f64; 3]>,
    /// Low stop of axis 0 (degrees).
    pub min_deg: Option<f64>,
    /// High stop of axis 0 (degrees).
    pub max_deg: Option<f64>,
    /// Max speed of axis 0 (rad/s).
    pub max_speed: Option<f64>,
}

/// A sensor in the dump.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct SensorJson {
    /// Class name.
    pub class: String,
    /// `setName`.
    pub name: Option<String>,
    /// Part it is mounted on.
    pub part: Option<String>,
    /// Robot type for `AgentState`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub robot_type: Option<i64>,
}

/// The whole dump.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct DumpJson {
    /// Bodies.
    pub bodies: Vec<BodyJson>,
    /// Joints.
    pub joints: Vec<JointJson>,
    /// Sensors.
    pub sensors: Vec<SensorJson>,
    /// Sum of body masses.
    pub total_mass: f64,
    /// Interpretation warnings.
    pub warnings: Vec<String>,
}

fn arr(v: &nalgebra::Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

impl DumpJson {
    /// Builds the dump structure.
    pub fn from_view(view: &PhysicsView) -> Self {
        let part = |i: Option<usize>| i.and_then(|i| view.bodies.get(i)).map(|b| b.name.clone());
        Self {
            bodies: view
                .bodies
                .iter()
                .map(|b| BodyJson {
                    name: b.name.clone(),
                    mass: b.mass,
                    shape: b.shape.map(|s| s.kind()),
                    size: b.shape.map(|s| s.size()).unwrap_or_default(),
                    position: arr(&b.pose.translation.vector),
                })
                .collect(),
            joints: view
                .joints
                .iter()
                .map(|j| {
                    let a0 = j.axes.first();
                    JointJson {
                        name: j.name.clone(),
                        perceptor: j.perceptor.clone(),
                        effector: j.effector.clone(),
                        kind: j.kind.as_str(),
                        parent: part(j.parent),
                        child: part(j.child),
                        anchor: j.anchor.map(|p| arr(&p.coords)),
                        axis: a0.and_then(|a| a.direction).map(|v| arr(&v)),
                        axis2: j.axes.get(1).and_then(|a| a.direction).map(|v| arr(&v)),
                        min_deg: a0.and_then(|a| a.low_stop_deg),
                        max_deg: a0.and_then(|a| a.high_stop_deg),
                        max_speed: a0.and_then(|a| a.max_speed),
                    }
                })
                .collect(),
            sensors: view
                .sensors
                .iter()
                .map(|s| SensorJson {
                    class: s.class.clone(),
                    name: s.name.clone(),
                    part: s.part.clone(),
                    robot_type: match s.kind {
                        SensorKind::AgentState { robot_type } => robot_type,
                        _ => None,
                    },
                })
                .collect(),
            total_mass: view.total_mass(),
            warnings: view.warnings.clone(),
        }
    }
}

/// Pretty JSON of a view.
pub fn to_json(view: &PhysicsView) -> String {
    // Serialising plain structs of strings and finite floats cannot fail;
    // fall back to an empty object rather than panic.
    serde_json::to_string_pretty(&DumpJson::from_view(view)).unwrap_or_else(|_| "{}".to_string())
}
