//! Building a [`PhysicsView`] from a [`Scene`].

use std::collections::HashMap;
use std::f64::consts::PI;

use nalgebra::{Point3, Vector3};

use super::{
    Body, Collider, Drag, Effector, FieldLine, Joint, JointAxis, JointKind, ObjectState,
    PhysicsView, Sensor, SensorKind, Shape, Surface, VisionSettings,
};
use crate::scene::{MethodCall, NodeId, Scene, SceneNode};

/// Collects warnings while reading numeric arguments.
struct Reader {
    warnings: Vec<String>,
}

impl Reader {
    /// Exactly `n` numeric arguments, or a warning and `None`.
    fn nums(&mut self, call: &MethodCall, n: usize) -> Option<Vec<f64>> {
        if call.args.len() != n {
            self.warn(
                call,
                &format!("expected {n} argument(s), got {}", call.args.len()),
            );
            return None;
        }
        let v: Option<Vec<f64>> = (0..n).map(|i| call.f64_arg(i)).collect();
        if v.is_none() {
            self.warn(call, "argument is not a number; call ignored");
        }
        v
    }

    fn one(&mut self, call: &MethodCall) -> Option<f64> {
        self.nums(call, 1).and_then(|v| v.first().copied())
    }

    fn flag(&mut self, call: &MethodCall) -> Option<bool> {
        if call.args.len() != 1 {
            self.warn(call, "expected one boolean argument");
            return None;
        }
        let b = call.bool_arg(0);
        if b.is_none() {
            self.warn(call, "argument is not a boolean; call ignored");
        }
        b
    }

    fn vec3(&mut self, call: &MethodCall) -> Option<Vector3<f64>> {
        self.nums(call, 3).map(|v| Vector3::new(v[0], v[1], v[2]))
    }

    fn warn(&mut self, call: &MethodCall, msg: &str) {
        self.warnings.push(format!(
            "{}: {} {:?}: {msg}",
            call.location, call.name, call.args
        ));
    }
}

fn is_joint_perceptor(class: &str) -> bool {
    matches!(
        class,
        "HingePerceptor" | "UniversalJointPerceptor" | "Hinge2Perceptor" | "SliderJointPerceptor"
    )
}

fn is_joint_effector(class: &str) -> bool {
    matches!(
        class,
        "HingeEffector" | "UniversalJointEffector" | "Hinge2Effector" | "SliderJointEffector"
    )
}

fn joint_kind(class: &str) -> Option<JointKind> {
    Some(match class {
        "HingeJoint" => JointKind::Hinge,
        "UniversalJoint" => JointKind::Universal,
        "FixedJoint" => JointKind::Fixed,
        "SliderJoint" => JointKind::Slider,
        "Hinge2Joint" => JointKind::Hinge2,
        _ => return None,
    })
}

struct Ctx<'a> {
    scene: &'a Scene,
    body_of_node: HashMap<NodeId, usize>,
    r: Reader,
}

impl Ctx<'_> {
    /// Name of the enclosing transform of `id`'s parent (the part a node belongs to).
    fn part(&self, id: NodeId) -> Option<String> {
        let t = self.scene.parent_transform(id)?;
        self.scene.node(t)?.name.clone()
    }

    /// The body beside a node: first RigidBody child of its enclosing transform.
    fn body_beside(&self, id: NodeId) -> Option<usize> {
        let t = self.scene.parent_transform(id)?;
        self.scene
            .children(t)
            .find(|c| self.body_of_node.contains_key(&c.id))
            .and_then(|c| self.body_of_node.get(&c.id).copied())
    }

    fn child_name(&self, node: &SceneNode, pred: fn(&str) -> bool) -> Option<String> {
        self.scene
            .children(node.id)
            .find(|c| pred(&c.class))
            .and_then(|c| c.name.clone())
    }

    fn body(&mut self, n: &SceneNode) -> Body {
        let mut mass = None;
        let mut shape = None;
        for c in &n.calls {
            let got = match c.name.as_str() {
                "setBoxTotal" => self.r.nums(c, 4).map(|v| {
                    (
                        v[0],
                        Shape::Box {
                            size: Vector3::new(v[1], v[2], v[3]),
                        },
                    )
                }),
                "setSphereTotal" => self
                    .r
                    .nums(c, 2)
                    .map(|v| (v[0], Shape::Sphere { radius: v[1] })),
                "setCapsuleTotal" => self.r.nums(c, 3).map(|v| {
                    (
                        v[0],
                        Shape::Capsule {
                            radius: v[1],
                            length: v[2],
                        },
                    )
                }),
                "setCylinderTotal" => self.r.nums(c, 3).map(|v| {
                    (
                        v[0],
                        Shape::Cylinder {
                            radius: v[1],
                            length: v[2],
                        },
                    )
                }),
                "setBox" => self.r.nums(c, 4).map(|v| {
                    (
                        v[0] * v[1] * v[2] * v[3],
                        Shape::Box {
                            size: Vector3::new(v[1], v[2], v[3]),
                        },
                    )
                }),
                "setSphere" => self.r.nums(c, 2).map(|v| {
                    (
                        v[0] * 4.0 / 3.0 * PI * v[1].powi(3),
                        Shape::Sphere { radius: v[1] },
                    )
                }),
                "setCapsule" => self.r.nums(c, 3).map(|v| {
                    let vol = PI * v[1] * v[1] * v[2] + 4.0 / 3.0 * PI * v[1].powi(3);
                    (
                        v[0] * vol,
                        Shape::Capsule {
                            radius: v[1],
                            length: v[2],
                        },
                    )
                }),
                "setCylinder" => self.r.nums(c, 3).map(|v| {
                    (
                        v[0] * PI * v[1] * v[1] * v[2],
                        Shape::Cylinder {
                            radius: v[1],
                            length: v[2],
                        },
                    )
                }),
                _ => None,
            };
            if let Some((m, s)) = got {
                mass = Some(m);
                shape = Some(s);
            }
        }
        let drag = self
            .scene
            .children(n.id)
            .find(|c| c.class == "DragController")
            .map(|d| {
                let mut drag = Drag::default();
                for c in &d.calls {
                    match c.name.as_str() {
                        "setLinearDrag" => drag.linear = self.r.one(c).or(drag.linear),
                        "setAngularDrag" => drag.angular = self.r.one(c).or(drag.angular),
                        _ => {}
                    }
                }
                drag
            });
        let name = self
            .part(n.id)
            .or_else(|| n.name.clone())
            .unwrap_or_else(|| n.class.clone());
        Body {
            node: n.id,
            name,
            body_name: n.name.clone(),
            mass,
            shape,
            pose: n.world,
            drag,
        }
    }

    fn surface(&mut self, n: &SceneNode) -> Surface {
        let mut s = Surface {
            class: n.class.clone(),
            ..Surface::default()
        };
        for c in &n.calls {
            match c.name.as_str() {
                "setContactBounceMode" => s.bounce_mode = self.r.flag(c).or(s.bounce_mode),
                "setContactBounceValue" => s.bounce = self.r.one(c).or(s.bounce),
                "setMinBounceVel" => s.min_bounce_vel = self.r.one(c).or(s.min_bounce_vel),
                "setContactSoftERPMode" => s.soft_erp_mode = self.r.flag(c).or(s.soft_erp_mode),
                "setContactSoftERP" => s.soft_erp = self.r.one(c).or(s.soft_erp),
                "setContactSoftCFMMode" => s.soft_cfm_mode = self.r.flag(c).or(s.soft_cfm_mode),
                "setContactSoftCFM" => s.soft_cfm = self.r.one(c).or(s.soft_cfm),
                "setContactSlipMode" => s.slip_mode = self.r.flag(c).or(s.slip_mode),
                "setContactSlip" => s.slip = self.r.one(c).or(s.slip),
                _ => {}
            }
        }
        s
    }

    fn collider(&mut self, n: &SceneNode) -> Collider {
        let mut shape = None;
        let mut not_collide_with = Vec::new();
        let mut freeze_effectors = Vec::new();
        for c in &n.calls {
            let got = match (n.class.as_str(), c.name.as_str()) {
                (_, "setBoxLengths") => self.r.vec3(c).map(|size| Shape::Box { size }),
                ("SphereCollider", "setRadius") => {
                    self.r.one(c).map(|radius| Shape::Sphere { radius })
                }
                ("CapsuleCollider", "setParams") => self.r.nums(c, 2).map(|v| Shape::Capsule {
                    radius: v[0],
                    length: v[1],
                }),
                ("CylinderCollider" | "CCylinderCollider", "setParams") => {
                    self.r.nums(c, 2).map(|v| Shape::Cylinder {
                        radius: v[0],
                        length: v[1],
                    })
                }
                ("PlaneCollider", "setParams") => self.r.nums(c, 4).map(|v| Shape::Plane {
                    normal: Vector3::new(v[0], v[1], v[2]),
                    d: v[3],
                }),
                (_, "addNotCollideWithColliderName") => {
                    match (c.args.first(), c.bool_arg(1)) {
                        (Some(name), Some(true)) => not_collide_with.push(name.clone()),
                        (Some(name), Some(false)) => not_collide_with.retain(|x| x != name),
                        _ => self.r.warn(c, "expected NAME and a boolean"),
                    }
                    None
                }
                (_, "addSCFreezeJointEffName") => {
                    freeze_effectors.extend(c.args.iter().cloned());
                    None
                }
                _ => None,
            };
            if got.is_some() {
                shape = got;
            }
        }
        let handlers: Vec<SceneNode> = self
            .scene
            .children(n.id)
            .filter(|c| {
                matches!(
                    c.class.as_str(),
                    "ContactJointHandler" | "TouchPerceptorHandler"
                )
            })
            .cloned()
            .collect();
        let surfaces = handlers.iter().map(|h| self.surface(h)).collect();
        Collider {
            node: n.id,
            class: n.class.clone(),
            name: n.name.clone(),
            part: self.part(n.id),
            shape,
            pose: n.world,
            body: self.body_beside(n.id),
            not_collide_with,
            freeze_effectors,
            surfaces,
            recorder: self
                .scene
                .children(n.id)
                .any(|c| c.class == "RecorderHandler"),
        }
    }

    fn joint(&mut self, n: &SceneNode, kind: JointKind) -> Joint {
        let axis_count = match kind {
            JointKind::Fixed => 0,
            JointKind::Hinge | JointKind::Slider => 1,
            JointKind::Universal | JointKind::Hinge2 => 2,
        };
        let mut axes = vec![JointAxis::default(); axis_count];
        let mut anchor = None;
        let mut attach = Vec::new();
        for c in &n.calls {
            let name = c.name.as_str();
            match name {
                "attach" => attach = c.args.clone(),
                "setAnchor" => {
                    anchor = self.r.vec3(c).map(|v| c.frame * Point3::from(v)).or(anchor);
                }
                "setAxis" | "setAxis1" | "setAxis2" => {
                    let i = usize::from(name == "setAxis2");
                    if let Some(v) = self.r.vec3(c) {
                        match axes.get_mut(i) {
                            Some(a) => a.direction = Some(c.frame.rotation * v),
                            None => self.r.warn(c, "joint has no such axis"),
                        }
                    }
                }
                "setJointMaxSpeed1" | "setJointMaxSpeed2" => {
                    let i = usize::from(name == "setJointMaxSpeed2");
                    if let Some(v) = self.r.one(c) {
                        match axes.get_mut(i) {
                            Some(a) => a.max_speed = Some(v),
                            None => self.r.warn(c, "joint has no such axis"),
                        }
                    }
                }
                "setLowStopDeg" | "setHighStopDeg" | "setMaxMotorForce" | "setCFM"
                | "setStopCFM" | "setStopERP" | "setFudgeFactor" | "setBounce" => {
                    let Some(v) = self.r.nums(c, 2) else { continue };
                    let idx = v[0];
                    let slot = (idx >= 0.0 && idx.fract() == 0.0)
                        .then(|| axes.get_mut(idx as usize))
                        .flatten();
                    let Some(a) = slot else {
                        self.r.warn(c, "joint has no such axis");
                        continue;
                    };
                    let field = match name {
                        "setLowStopDeg" => &mut a.low_stop_deg,
                        "setHighStopDeg" => &mut a.high_stop_deg,
                        "setMaxMotorForce" => &mut a.max_motor_force,
                        "setCFM" => &mut a.cfm,
                        "setStopCFM" => &mut a.stop_cfm,
                        "setStopERP" => &mut a.stop_erp,
                        "setFudgeFactor" => &mut a.fudge_factor,
                        _ => &mut a.bounce,
                    };
                    *field = Some(v[1]);
                }
                _ => {}
            }
        }
        let mut resolve = |path: Option<&String>| -> Option<usize> {
            let path = path?;
            let target = self.scene.resolve_path(n.id, path);
            let idx = target.and_then(|t| self.body_of_node.get(&t).copied());
            if idx.is_none() {
                self.r.warnings.push(format!(
                    "joint at {:?}: attach path '{path}' does not name a body",
                    n.origin
                ));
            }
            idx
        };
        let child = resolve(attach.first());
        let parent = resolve(attach.get(1));
        let perceptor = self.child_name(n, is_joint_perceptor);
        Joint {
            node: n.id,
            kind,
            name: n.name.clone().or_else(|| perceptor.clone()),
            perceptor,
            effector: self.child_name(n, is_joint_effector),
            attach,
            child,
            parent,
            anchor,
            axes,
        }
    }

    fn sensor_kind(&mut self, n: &SceneNode) -> Option<SensorKind> {
        Some(match n.class.as_str() {
            "GyroRatePerceptor" => SensorKind::Gyro,
            "Accelerometer" => SensorKind::Accelerometer,
            "ForceResistancePerceptor" => SensorKind::ForceResistance,
            "TimePerceptor" => SensorKind::Time,
            "GameStatePerceptor" => SensorKind::GameState,
            "HearPerceptor" => SensorKind::Hear,
            "AgentState" => SensorKind::AgentState {
                robot_type: n
                    .last_call("setRobotType")
                    .and_then(|c| c.f64_arg(0))
                    .filter(|t| t.fract() == 0.0)
                    .map(|t| t as i64),
            },
            "RestrictedVisionPerceptor" | "VisionPerceptor" => SensorKind::Vision(self.vision(n)),
            c if c.ends_with("Perceptor") && !is_joint_perceptor(c) => SensorKind::Other,
            _ => return None,
        })
    }

    fn vision(&mut self, n: &SceneNode) -> VisionSettings {
        let mut v = VisionSettings::default();
        for c in &n.calls {
            let pair = |r: &mut Reader| r.nums(c, 2).map(|x| (x[0], x[1]));
            match c.name.as_str() {
                "setViewCones" => v.view_cones = pair(&mut self.r).or(v.view_cones),
                "setPanRange" => v.pan_range = pair(&mut self.r).or(v.pan_range),
                "setTiltRange" => v.tilt_range = pair(&mut self.r).or(v.tilt_range),
                "setSenseMyPos" => v.sense_my_pos = self.r.flag(c).or(v.sense_my_pos),
                "setSenseMyOrien" => v.sense_my_orien = self.r.flag(c).or(v.sense_my_orien),
                "setSenseBallPos" => v.sense_ball_pos = self.r.flag(c).or(v.sense_ball_pos),
                "setStaticSenseAxis" => {
                    v.static_sense_axis = self.r.flag(c).or(v.static_sense_axis)
                }
                "addNoise" => v.add_noise = self.r.flag(c).or(v.add_noise),
                "setSenseLine" => v.sense_line = self.r.flag(c).or(v.sense_line),
                "setInterval" => v.interval = self.r.one(c).or(v.interval),
                "setNoiseParams" => {
                    v.noise_params = self
                        .r
                        .nums(c, 4)
                        .map(|x| [x[0], x[1], x[2], x[3]])
                        .or(v.noise_params)
                }
                _ => {}
            }
        }
        v
    }
}

impl PhysicsView {
    /// Extracts the typed view from an evaluated scene.
    pub fn from_scene(scene: &Scene) -> Self {
        let order = scene.descendants(scene.root());
        let mut ctx = Ctx {
            scene,
            body_of_node: HashMap::new(),
            r: Reader {
                warnings: Vec::new(),
            },
        };
        let mut view = PhysicsView::default();
        for id in &order {
            if let Some(n) = scene
                .node(*id)
                .filter(|n| n.class == "RigidBody" || n.class == "Body")
            {
                ctx.body_of_node.insert(n.id, view.bodies.len());
                let b = ctx.body(n);
                view.bodies.push(b);
            }
        }
        for id in &order {
            let Some(n) = scene.node(*id) else { continue };
            let class = n.class.as_str();
            if let Some(kind) = joint_kind(class) {
                let j = ctx.joint(n, kind);
                view.joints.push(j);
            } else if class.ends_with("Collider") {
                let c = ctx.collider(n);
                view.colliders.push(c);
            } else if class.ends_with("Effector") {
                view.effectors.push(Effector {
                    node: n.id,
                    class: n.class.clone(),
                    name: n.name.clone(),
                    part: ctx.part(n.id),
                });
            } else if class == "ObjectState" {
                view.object_states.push(ObjectState {
                    node: n.id,
                    id: n.last_call("setID").and_then(|c| c.args.first().cloned()),
                    percept_name: n
                        .last_call("setPerceptName")
                        .and_then(|c| c.args.first().cloned()),
                    part: ctx.part(n.id),
                    position: n.world_position(),
                });
            } else if class == "Line" {
                let begin = n.last_call("setBeginPoint").and_then(|c| ctx.r.vec3(c));
                let end = n.last_call("setEndPoint").and_then(|c| ctx.r.vec3(c));
                if let (Some(b), Some(e)) = (begin, end) {
                    view.lines.push(FieldLine {
                        node: n.id,
                        begin: n.world * Point3::from(b),
                        end: n.world * Point3::from(e),
                    });
                }
            } else if let Some(kind) = ctx.sensor_kind(n) {
                view.sensors.push(Sensor {
                    node: n.id,
                    class: n.class.clone(),
                    kind,
                    name: n.name.clone(),
                    part: ctx.part(n.id),
                    body: ctx.body_beside(n.id),
                });
            }
        }
        view.warnings = ctx.r.warnings;
        view
    }
}
