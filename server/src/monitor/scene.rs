//! The scene graph a monitor sees (§6.1), built from the evaluated `.rsg` scenes: the static
//! field once, and for each robot model a template whose part transforms follow the world.
//!
//! Emission follows SimSpark: transforms, meshes, single-material shapes and lights become
//! `(nd ...)`; every other node (spaces, bodies, colliders, perceptors) is skipped and its
//! children are emitted at its level. Transforms are emitted one for one (the robot's mesh
//! rotation stays under its part transform, as in the recorded transcripts), so each `SLT` is
//! relative to the nearest emitted transform above it.

use nalgebra::Isometry3;
use spark_protocol::agent::Side;
use spark_protocol::monitor::{Light, Matrix4, Mesh, MeshLoad, Node, NodeKind, Shape, StaticMesh};
use spark_rsg::robot::Shape as Geometry;
use spark_rsg::{NodeId, PhysicsView, Scene, SceneNode};

use crate::world::{RobotId, World};

/// An isometry as SimSpark's column-major `SLT` matrix.
pub fn matrix(iso: &Isometry3<f64>) -> Matrix4 {
    let h = iso.to_homogeneous();
    let mut m = [0.0; 16];
    m.copy_from_slice(h.as_slice());
    Matrix4(m)
}

/// Materials an obj file brings (SimSpark reads them from the file; Spark-RS ships no obj
/// files, so the lists are the ones SimSpark 0.7.3 sends for its models).
fn obj_materials(path: &str) -> Vec<String> {
    let name = path.rsplit('/').next().unwrap_or(path);
    let stem = name.strip_suffix(".obj").unwrap_or(name);
    let typed = |prefix: &str| -> Option<Vec<String>> {
        let t = stem.strip_prefix(prefix)?;
        let mut list = Vec::new();
        if !t.is_empty() && t != "4" {
            list.push(format!("matType{t}"));
        }
        list.push("naowhite".to_owned());
        Some(list)
    };
    let fixed = |names: &[&str]| names.iter().map(|s| (*s).to_owned()).collect();
    match stem {
        "naosoccerfield" => fixed(&["None_rcs-naofield.png"]),
        "skybox" => (1..=6)
            .map(|i| format!("Material_skyrender_000{i}.tif"))
            .collect(),
        "leftsoccergoal" => fixed(&["naogoalnet", "yellow"]),
        "rightsoccergoal" => fixed(&["naogoalnet", "sky-blue"]),
        "soccerball" => fixed(&["soccerball_rcs-soccerball.png"]),
        "naohead" => fixed(&["naoblack", "naogrey", "naowhite"]),
        "rlowerarm" | "llowerarm" | "rthigh" | "lthigh" | "rfoot" | "lfoot" => fixed(&["naowhite"]),
        _ => typed("naobody")
            .or_else(|| typed("rupperarm"))
            .or_else(|| typed("lupperarm"))
            .or_else(|| typed("rshank"))
            .or_else(|| typed("lshank"))
            .unwrap_or_default(),
    }
}

/// The kind of the node a scene node emits, or `None` if SimSpark skips it.
fn emitted_kind(scene: &Scene, n: &SceneNode) -> Option<NodeKind> {
    if n.is_transform() {
        return Some(NodeKind::Transform(Matrix4::IDENTITY));
    }
    match n.class.as_str() {
        "StaticMesh" => {
            let m = scene.meshes().into_iter().find(|m| m.node == n.id)?;
            let path = m.path.clone().unwrap_or_default();
            let materials = if m.materials.is_empty() {
                obj_materials(&path)
            } else {
                m.materials.clone()
            };
            Some(NodeKind::StaticMesh(StaticMesh {
                mesh: Mesh {
                    visible: true,
                    transparent: m.transparent,
                    load: MeshLoad::Named {
                        name: path,
                        params: m.load_params.clone(),
                    },
                    scale: [m.scale.x, m.scale.y, m.scale.z],
                },
                materials,
            }))
        }
        "Light" => {
            let l = scene.lights().into_iter().find(|l| l.node == n.id)?;
            let one = [1.0; 4];
            Some(NodeKind::Light(Light {
                diffuse: l.diffuse.unwrap_or(one),
                ambient: l.ambient.unwrap_or(one),
                specular: l.specular.unwrap_or(one),
            }))
        }
        "Box" | "Sphere" | "Capsule" | "Cylinder" | "SingleMatNode" => {
            let s = scene.visual_shapes().into_iter().find(|s| s.node == n.id)?;
            let k = s.scale;
            let (load, scale) = match s.geometry {
                Some(Geometry::Box { size }) => (
                    MeshLoad::UnitBox,
                    [size.x * k.x, size.y * k.y, size.z * k.z],
                ),
                Some(Geometry::Sphere { radius }) => (
                    MeshLoad::UnitSphere,
                    [radius * k.x, radius * k.y, radius * k.z],
                ),
                Some(Geometry::Capsule { radius, length }) => {
                    (MeshLoad::Capsule { radius, length }, [k.x, k.y, k.z])
                }
                Some(Geometry::Cylinder { radius, length }) => {
                    (MeshLoad::Cylinder { radius, length }, [k.x, k.y, k.z])
                }
                // Unsized (or a plane, which is no visual shape): a unit box at the node's scale.
                None | Some(Geometry::Plane { .. }) => (MeshLoad::UnitBox, [k.x, k.y, k.z]),
            };
            Some(NodeKind::Shape(Shape {
                mesh: Mesh {
                    // The selection marker shows only for a selected player.
                    visible: n.name.as_deref() != Some("SelectionMarker"),
                    transparent: s.transparent,
                    load,
                    scale,
                },
                material: s.material.clone(),
            }))
        }
        _ => None,
    }
}

/// One emitted node of a template, in depth-first order.
#[derive(Debug, Clone)]
struct TemplateNode {
    /// Index of the emitted parent in the template (`None`: top of the subtree).
    parent: Option<usize>,
    /// What it is (a transform's matrix is filled in per update).
    kind: NodeKind,
    /// Transform relative to the emitted parent transform, in the model.
    local: Isometry3<f64>,
    /// For a part transform: the body that moves it and the transform's pose in that body's
    /// frame.
    driver: Option<(String, Isometry3<f64>)>,
    /// The mesh gets `matNum<unum>` after init (SimSpark numbers the torso and right thigh).
    numbered: bool,
}

/// Emitted nodes of a scene below `root`, depth first, with their model transforms.
fn flatten(scene: &Scene, drivers: &[(NodeId, String, Isometry3<f64>)]) -> Vec<TemplateNode> {
    let mut out = Vec::new();
    // (scene node, emitted parent index, world of the emitted parent transform)
    let mut stack: Vec<(NodeId, Option<usize>, Isometry3<f64>)> = scene
        .children(scene.root())
        .map(|c| (c.id, None, Isometry3::identity()))
        .collect();
    stack.reverse();
    while let Some((id, parent, parent_world)) = stack.pop() {
        let Some(n) = scene.node(id) else { continue };
        let (child_parent, child_world) = match emitted_kind(scene, n) {
            Some(kind) => {
                let is_transform = matches!(kind, NodeKind::Transform(_));
                let numbered = match &kind {
                    NodeKind::StaticMesh(m) => {
                        let name = m.mesh.load.name();
                        name.starts_with("models/naobody") || name == "models/rthigh.obj"
                    }
                    _ => false,
                };
                let driver = drivers
                    .iter()
                    .find(|(node, _, _)| *node == id)
                    .map(|(_, part, offset)| (part.clone(), *offset));
                out.push(TemplateNode {
                    parent,
                    kind,
                    local: parent_world.inverse() * n.world,
                    driver,
                    numbered,
                });
                let me = out.len() - 1;
                if is_transform {
                    (Some(me), n.world)
                } else {
                    (Some(me), parent_world)
                }
            }
            None => (parent, parent_world),
        };
        for c in n.children.iter().rev() {
            stack.push((*c, child_parent, child_world));
        }
    }
    out
}

/// Turns a flat template (with the transforms to send) into a node tree.
fn tree(
    nodes: &[TemplateNode],
    locals: &[Matrix4],
    edit: impl Fn(usize, &mut NodeKind),
) -> Vec<Node> {
    let mut built: Vec<Option<Node>> = Vec::with_capacity(nodes.len());
    for (i, t) in nodes.iter().enumerate() {
        let mut kind = t.kind.clone();
        if let (NodeKind::Transform(m), Some(l)) = (&mut kind, locals.get(i)) {
            *m = *l;
        }
        edit(i, &mut kind);
        built.push(Some(Node::new(kind)));
    }
    // Children come after their parent, so attaching from the back keeps file order.
    let mut top = Vec::new();
    for i in (0..nodes.len()).rev() {
        let Some(node) = built[i].take() else {
            continue;
        };
        match nodes[i]
            .parent
            .and_then(|p| built.get_mut(p))
            .and_then(Option::as_mut)
        {
            Some(parent) => parent.children.insert(0, node),
            None => top.insert(0, node),
        }
    }
    top
}

/// The static scene of a field file (`spark_rsg::SOCCER_FIELD`): lights, field, goals,
/// walls, markers and the ball, each transform relative to its emitted parent.
pub fn field(scene: &Scene) -> Vec<Node> {
    let nodes = flatten(scene, &[]);
    let locals: Vec<Matrix4> = nodes.iter().map(|n| matrix(&n.local)).collect();
    tree(&nodes, &locals, |_, _| {})
}

/// Index of the ball among the field's top-level nodes: the transform holding the
/// `soccerball` mesh (its transform follows the world's ball each update).
pub fn ball_index(field: &[Node]) -> Option<usize> {
    field.iter().position(|n| {
        matches!(n.kind, NodeKind::Transform(_))
            && n.children.iter().any(|c| {
                matches!(&c.kind, NodeKind::StaticMesh(m) if m.mesh.load.name().contains("soccerball"))
            })
    })
}

/// A robot model's visual subtree, ready to follow a robot in the world.
#[derive(Debug, Clone)]
pub struct RobotTemplate {
    nodes: Vec<TemplateNode>,
}

impl RobotTemplate {
    /// The template of a robot scene and its physics view (which says which transform each
    /// body moves).
    pub fn new(scene: &Scene, view: &PhysicsView) -> RobotTemplate {
        let drivers: Vec<(NodeId, String, Isometry3<f64>)> = view
            .bodies
            .iter()
            .filter_map(|b| {
                let t = scene.enclosing_transform(b.node)?;
                let world = scene.node(t)?.world;
                Some((t, b.name.clone(), b.pose.inverse() * world))
            })
            .collect();
        RobotTemplate {
            nodes: flatten(scene, &drivers),
        }
    }

    /// Number of emitted nodes below the robot's container.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Whether the template emits nothing.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// Local transforms (relative to the emitted parent) of every template node for the
    /// robot's current pose. A part transform is its body's world pose composed with the
    /// transform's offset in that body; everything else keeps its model offset.
    pub fn locals(&self, world: &World, robot: RobotId) -> Vec<Matrix4> {
        self.locals_with(|part| world.body_pose(robot, part))
    }

    fn locals_with(&self, pose: impl Fn(&str) -> Option<Isometry3<f64>>) -> Vec<Matrix4> {
        let mut worlds: Vec<Isometry3<f64>> = Vec::with_capacity(self.nodes.len());
        let mut locals = Vec::with_capacity(self.nodes.len());
        for t in &self.nodes {
            // The emitted parent of a transform is a transform (meshes have no children).
            let parent = t
                .parent
                .and_then(|p| worlds.get(p).copied())
                .unwrap_or_else(Isometry3::identity);
            let driven = t
                .driver
                .as_ref()
                .and_then(|(part, offset)| pose(part).map(|p| p * offset));
            let (world, local) = match driven {
                Some(w) => (w, parent.inverse() * w),
                None => (parent * t.local, t.local),
            };
            worlds.push(world);
            locals.push(matrix(&local));
        }
        locals
    }

    /// The robot's top-level node: an identity container (so RoboViz climbs to it) holding
    /// the subtree with `locals` ([`RobotTemplate::locals`]); after init every mesh lists
    /// the team material and the torso and right thigh the number.
    pub fn node(&self, locals: &[Matrix4], registration: Option<(Side, i64)>) -> Node {
        let children = tree(&self.nodes, locals, |i, kind| {
            let (Some((side, unum)), NodeKind::StaticMesh(m)) = (registration, kind) else {
                return;
            };
            let team = match side {
                Side::Left => "matLeft",
                Side::Right => "matRight",
            };
            m.materials.insert(0, team.to_owned());
            if self.nodes.get(i).is_some_and(|t| t.numbered) {
                m.materials.insert(0, format!("matNum{unum}"));
            }
        });
        Node {
            kind: NodeKind::Transform(Matrix4::IDENTITY),
            children,
        }
    }
}

#[cfg(test)]
#[path = "scene_tests.rs"]
mod tests;
