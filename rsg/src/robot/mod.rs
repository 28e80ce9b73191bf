//! A typed physics view of an evaluated scene: bodies, colliders, joints,
//! sensors, effectors, object states and field lines.
//!
//! Built by [`PhysicsView::from_scene`]. Numbers come from the method calls'
//! string arguments; an argument that is not a number makes that call
//! ineffective (as a failed conversion does in SimSpark) and is reported in
//! [`PhysicsView::warnings`].

mod compare;
mod extract;

pub use compare::robot_differences;

use nalgebra::{Isometry3, Point3, Vector3};

use crate::scene::NodeId;

/// Mass distribution / collision geometry of a body or collider.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shape {
    /// Box with full side lengths.
    Box {
        /// Side lengths (x, y, z).
        size: Vector3<f64>,
    },
    /// Sphere.
    Sphere {
        /// Radius.
        radius: f64,
    },
    /// Capsule along local z.
    Capsule {
        /// Radius.
        radius: f64,
        /// Length of the cylindrical part.
        length: f64,
    },
    /// Cylinder along local z.
    Cylinder {
        /// Radius.
        radius: f64,
        /// Length.
        length: f64,
    },
    /// Plane `a x + b y + c z = d`.
    Plane {
        /// Normal (a, b, c).
        normal: Vector3<f64>,
        /// Offset d.
        d: f64,
    },
}

impl Shape {
    /// The size as a flat list: box (x, y, z), sphere (r), capsule/cylinder (r, len), plane (a, b, c, d).
    pub fn size(&self) -> Vec<f64> {
        match *self {
            Shape::Box { size } => vec![size.x, size.y, size.z],
            Shape::Sphere { radius } => vec![radius],
            Shape::Capsule { radius, length } | Shape::Cylinder { radius, length } => {
                vec![radius, length]
            }
            Shape::Plane { normal, d } => vec![normal.x, normal.y, normal.z, d],
        }
    }

    /// A short kind name: `box`, `sphere`, `capsule`, `cylinder`, `plane`.
    pub fn kind(&self) -> &'static str {
        match self {
            Shape::Box { .. } => "box",
            Shape::Sphere { .. } => "sphere",
            Shape::Capsule { .. } => "capsule",
            Shape::Cylinder { .. } => "cylinder",
            Shape::Plane { .. } => "plane",
        }
    }
}

/// `DragController` values.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Drag {
    /// `setLinearDrag`.
    pub linear: Option<f64>,
    /// `setAngularDrag`.
    pub angular: Option<f64>,
}

/// A `RigidBody`.
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    /// The RigidBody node.
    pub node: NodeId,
    /// Part name: the name of the enclosing transform (`body`, `rthigh`, `Ball`).
    pub name: String,
    /// The RigidBody's own name (`boxBody`, `sphereBody`, `capsuleBody`).
    pub body_name: Option<String>,
    /// Total mass (kg), from `set*Total` or density × volume for `setBox`/`setSphere`/`setCapsule`.
    pub mass: Option<f64>,
    /// Mass distribution shape.
    pub shape: Option<Shape>,
    /// World pose of the body frame.
    pub pose: Isometry3<f64>,
    /// Drag from a child `DragController`.
    pub drag: Option<Drag>,
}

impl Body {
    /// World position.
    pub fn position(&self) -> Point3<f64> {
        Point3::from(self.pose.translation.vector)
    }
}

/// Contact surface parameters from a `ContactJointHandler`/`TouchPerceptorHandler`.
/// `None` = not set by the file (the server applies its defaults).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Surface {
    /// Handler class.
    pub class: String,
    /// `setContactBounceMode`.
    pub bounce_mode: Option<bool>,
    /// `setContactBounceValue`.
    pub bounce: Option<f64>,
    /// `setMinBounceVel`.
    pub min_bounce_vel: Option<f64>,
    /// `setContactSoftERPMode`.
    pub soft_erp_mode: Option<bool>,
    /// `setContactSoftERP`.
    pub soft_erp: Option<f64>,
    /// `setContactSoftCFMMode`.
    pub soft_cfm_mode: Option<bool>,
    /// `setContactSoftCFM`.
    pub soft_cfm: Option<f64>,
    /// `setContactSlipMode`.
    pub slip_mode: Option<bool>,
    /// `setContactSlip`.
    pub slip: Option<f64>,
}

/// A collider (`BoxCollider`, `SphereCollider`, `CapsuleCollider`, `PlaneCollider`, ...).
#[derive(Debug, Clone, PartialEq)]
pub struct Collider {
    /// The collider node.
    pub node: NodeId,
    /// Class name.
    pub class: String,
    /// `setName`.
    pub name: Option<String>,
    /// Name of the enclosing transform.
    pub part: Option<String>,
    /// Geometry.
    pub shape: Option<Shape>,
    /// World pose.
    pub pose: Isometry3<f64>,
    /// Index into [`PhysicsView::bodies`] of the owning body (the RigidBody beside it).
    pub body: Option<usize>,
    /// `addNotCollideWithColliderName NAME true` entries.
    pub not_collide_with: Vec<String>,
    /// `addSCFreezeJointEffName` entries (effectors frozen on self-collision).
    pub freeze_effectors: Vec<String>,
    /// Contact handlers among the children.
    pub surfaces: Vec<Surface>,
    /// Whether a `RecorderHandler` child is present (goal box, ball).
    pub recorder: bool,
}

/// Joint kinds.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum JointKind {
    /// `HingeJoint`.
    Hinge,
    /// `UniversalJoint`.
    Universal,
    /// `FixedJoint`.
    Fixed,
    /// `SliderJoint`.
    Slider,
    /// `Hinge2Joint`.
    Hinge2,
}

impl JointKind {
    /// Lower-case name.
    pub fn as_str(&self) -> &'static str {
        match self {
            JointKind::Hinge => "hinge",
            JointKind::Universal => "universal",
            JointKind::Fixed => "fixed",
            JointKind::Slider => "slider",
            JointKind::Hinge2 => "hinge2",
        }
    }
}

/// Per-axis joint parameters (index = the axis argument of the ODE methods).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct JointAxis {
    /// World direction (from `setAxis`/`setAxis1`/`setAxis2`, rotated by the parent transform).
    pub direction: Option<Vector3<f64>>,
    /// `setLowStopDeg`.
    pub low_stop_deg: Option<f64>,
    /// `setHighStopDeg`.
    pub high_stop_deg: Option<f64>,
    /// `setMaxMotorForce`.
    pub max_motor_force: Option<f64>,
    /// `setCFM`.
    pub cfm: Option<f64>,
    /// `setStopCFM`.
    pub stop_cfm: Option<f64>,
    /// `setStopERP`.
    pub stop_erp: Option<f64>,
    /// `setFudgeFactor`.
    pub fudge_factor: Option<f64>,
    /// `setBounce`.
    pub bounce: Option<f64>,
    /// `setJointMaxSpeed1`/`setJointMaxSpeed2` (rad/s).
    pub max_speed: Option<f64>,
}

/// A joint.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// The joint node.
    pub node: NodeId,
    /// Kind.
    pub kind: JointKind,
    /// `setName` of the joint, else the perceptor name.
    pub name: Option<String>,
    /// Name of the child `HingePerceptor`/`UniversalJointPerceptor`.
    pub perceptor: Option<String>,
    /// Name of the child `HingeEffector`/`UniversalJointEffector`.
    pub effector: Option<String>,
    /// The `attach` paths as written (body1, body2).
    pub attach: Vec<String>,
    /// Index into [`PhysicsView::bodies`] of body1 (the moving child part).
    pub child: Option<usize>,
    /// Index of body2 (the parent part); `None` = attached to the world.
    pub parent: Option<usize>,
    /// World anchor (`setAnchor`, given relative to the joint's transform).
    pub anchor: Option<Point3<f64>>,
    /// Axes: 1 for hinge/slider, 2 for universal/hinge2, 0 for fixed.
    pub axes: Vec<JointAxis>,
}

/// Sensor classes interpreted by the view.
#[derive(Debug, Clone, PartialEq)]
pub enum SensorKind {
    /// `GyroRatePerceptor`.
    Gyro,
    /// `Accelerometer`.
    Accelerometer,
    /// `ForceResistancePerceptor`.
    ForceResistance,
    /// `RestrictedVisionPerceptor` / `VisionPerceptor`.
    Vision(VisionSettings),
    /// `TimePerceptor`.
    Time,
    /// `GameStatePerceptor`.
    GameState,
    /// `HearPerceptor`.
    Hear,
    /// `AgentState` with `setRobotType`.
    AgentState {
        /// Robot type.
        robot_type: Option<i64>,
    },
    /// `TouchPerceptor` and other perceptors kept by class.
    Other,
}

/// `RestrictedVisionPerceptor` settings (`None` = not set).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct VisionSettings {
    /// `setViewCones h v` (degrees).
    pub view_cones: Option<(f64, f64)>,
    /// `setSenseMyPos`.
    pub sense_my_pos: Option<bool>,
    /// `setSenseMyOrien`.
    pub sense_my_orien: Option<bool>,
    /// `setSenseBallPos`.
    pub sense_ball_pos: Option<bool>,
    /// `setStaticSenseAxis`.
    pub static_sense_axis: Option<bool>,
    /// `addNoise`.
    pub add_noise: Option<bool>,
    /// `setInterval` (cycles).
    pub interval: Option<f64>,
    /// `setSenseLine`.
    pub sense_line: Option<bool>,
    /// `setNoiseParams sd sphi stheta cal`.
    pub noise_params: Option<[f64; 4]>,
    /// `setPanRange lo hi`.
    pub pan_range: Option<(f64, f64)>,
    /// `setTiltRange lo hi`.
    pub tilt_range: Option<(f64, f64)>,
}

/// A perceptor.
#[derive(Debug, Clone, PartialEq)]
pub struct Sensor {
    /// The node.
    pub node: NodeId,
    /// Class name.
    pub class: String,
    /// Interpreted kind.
    pub kind: SensorKind,
    /// `setName` (`torso`, `rf`, ...).
    pub name: Option<String>,
    /// Name of the enclosing transform (the part it is mounted on).
    pub part: Option<String>,
    /// Index of the body in that part, if it has one.
    pub body: Option<usize>,
}

/// An effector (beam, say, init, sync, pass, joint effectors, ...).
#[derive(Debug, Clone, PartialEq)]
pub struct Effector {
    /// The node.
    pub node: NodeId,
    /// Class name.
    pub class: String,
    /// `setName`.
    pub name: Option<String>,
    /// Name of the enclosing transform.
    pub part: Option<String>,
}

/// An `ObjectState` (vision identity of a part or landmark).
#[derive(Debug, Clone, PartialEq)]
pub struct ObjectState {
    /// The node.
    pub node: NodeId,
    /// `setID` (robot parts).
    pub id: Option<String>,
    /// `setPerceptName` (landmarks `F1L`…`G2R`, ball `B`).
    pub percept_name: Option<String>,
    /// Name of the enclosing transform.
    pub part: Option<String>,
    /// World position.
    pub position: Point3<f64>,
}

/// A field `Line` (world coordinates).
#[derive(Debug, Clone, PartialEq)]
pub struct FieldLine {
    /// The node.
    pub node: NodeId,
    /// `setBeginPoint`.
    pub begin: Point3<f64>,
    /// `setEndPoint`.
    pub end: Point3<f64>,
}

/// The typed view of a scene.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PhysicsView {
    /// Rigid bodies in file order.
    pub bodies: Vec<Body>,
    /// Colliders in file order.
    pub colliders: Vec<Collider>,
    /// Joints in file order.
    pub joints: Vec<Joint>,
    /// Perceptors (except joint perceptors, which are in [`Joint`]).
    pub sensors: Vec<Sensor>,
    /// Effectors, including joint effectors.
    pub effectors: Vec<Effector>,
    /// Object states.
    pub object_states: Vec<ObjectState>,
    /// Field lines.
    pub lines: Vec<FieldLine>,
    /// Calls that could not be interpreted (bad numbers, wrong arity, unresolved paths).
    pub warnings: Vec<String>,
}

impl PhysicsView {
    /// A body by part name.
    pub fn body(&self, name: &str) -> Option<&Body> {
        self.bodies.iter().find(|b| b.name == name)
    }

    /// A joint by perceptor name.
    pub fn joint(&self, perceptor: &str) -> Option<&Joint> {
        self.joints
            .iter()
            .find(|j| j.perceptor.as_deref() == Some(perceptor))
    }

    /// Sum of all body masses.
    pub fn total_mass(&self) -> f64 {
        self.bodies.iter().filter_map(|b| b.mass).sum()
    }

    /// Object states with a percept name (landmarks and the ball).
    pub fn landmarks(&self) -> impl Iterator<Item = &ObjectState> {
        self.object_states
            .iter()
            .filter(|o| o.percept_name.is_some())
    }

    /// The robot type from `AgentState`, if any.
    pub fn robot_type(&self) -> Option<i64> {
        self.sensors.iter().find_map(|s| match s.kind {
            SensorKind::AgentState { robot_type } => robot_type,
            _ => None,
        })
    }
}
