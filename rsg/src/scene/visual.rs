//! What the monitor needs from the scene: meshes, single-material shapes and lights.

use nalgebra::Vector3;

use super::{NodeId, Scene, SceneNode};
use crate::robot::Shape;

/// A `StaticMesh` node.
#[derive(Debug, Clone, PartialEq)]
pub struct Mesh {
    /// The node.
    pub node: NodeId,
    /// Model path given to `load` (quotes stripped).
    pub path: Option<String>,
    /// Extra `load` parameters.
    pub load_params: Vec<String>,
    /// `setScale` (1,1,1 when absent).
    pub scale: Vector3<f64>,
    /// Whether `setTransparent` was called.
    pub transparent: bool,
    /// Materials from `resetMaterials` / `setMaterial`, in call order.
    pub materials: Vec<String>,
}

/// A `Box`/`Sphere`/`Capsule`/`Cylinder`/`SingleMatNode` node.
#[derive(Debug, Clone, PartialEq)]
pub struct VisualShape {
    /// The node.
    pub node: NodeId,
    /// Class name.
    pub class: String,
    /// Size: the same geometry type as the physics view's; `None` for a shape class whose size
    /// methods were absent or unreadable.
    pub geometry: Option<Shape>,
    /// `setMaterial`.
    pub material: Option<String>,
    /// `setScale` (1,1,1 when absent).
    pub scale: Vector3<f64>,
    /// `setTransparent` was called.
    pub transparent: bool,
}

/// A `Light` node (RGBA colours).
#[derive(Debug, Clone, PartialEq)]
pub struct Light {
    /// The node.
    pub node: NodeId,
    /// `setDiffuse`.
    pub diffuse: Option<[f64; 4]>,
    /// `setAmbient`.
    pub ambient: Option<[f64; 4]>,
    /// `setSpecular`.
    pub specular: Option<[f64; 4]>,
}

fn scale_of(n: &SceneNode) -> Vector3<f64> {
    n.last_call("setScale")
        .and_then(|c| c.vec3_arg(0))
        .unwrap_or_else(|| Vector3::new(1.0, 1.0, 1.0))
}

fn rgba(n: &SceneNode, m: &str) -> Option<[f64; 4]> {
    let c = n.last_call(m)?;
    Some([c.f64_arg(0)?, c.f64_arg(1)?, c.f64_arg(2)?, c.f64_arg(3)?])
}

impl Scene {
    /// All `StaticMesh` nodes in file order.
    pub fn meshes(&self) -> Vec<Mesh> {
        self.nodes_of_class("StaticMesh")
            .map(|n| {
                let load = n.last_call("load");
                let mut materials = Vec::new();
                for c in &n.calls {
                    match c.name.as_str() {
                        "resetMaterials" => materials = c.args.clone(),
                        "setMaterial" => materials.extend(c.args.iter().cloned()),
                        _ => {}
                    }
                }
                Mesh {
                    node: n.id,
                    path: load.and_then(|c| c.args.first().cloned()),
                    load_params: load
                        .map(|c| c.args.iter().skip(1).cloned().collect())
                        .unwrap_or_default(),
                    scale: scale_of(n),
                    transparent: n.last_call("setTransparent").is_some(),
                    materials,
                }
            })
            .collect()
    }

    /// All single-material shape nodes in file order.
    pub fn visual_shapes(&self) -> Vec<VisualShape> {
        self.descendants(self.root())
            .into_iter()
            .filter_map(|id| self.node(id))
            .filter(|n| {
                matches!(
                    n.class.as_str(),
                    "Box" | "Sphere" | "Capsule" | "Cylinder" | "SingleMatNode"
                )
            })
            .map(|n| {
                let params = n.last_call("setParams");
                let rl = |c: Option<&super::MethodCall>| {
                    c.and_then(|c| Some((c.f64_arg(0)?, c.f64_arg(1)?)))
                };
                let geometry = match n.class.as_str() {
                    "Box" => n
                        .last_call("setExtents")
                        .and_then(|c| c.vec3_arg(0))
                        .map(|size| Shape::Box { size }),
                    "Sphere" => n
                        .last_call("setRadius")
                        .and_then(|c| c.f64_arg(0))
                        .map(|radius| Shape::Sphere { radius }),
                    "Capsule" => {
                        rl(params).map(|(radius, length)| Shape::Capsule { radius, length })
                    }
                    "Cylinder" => {
                        rl(params).map(|(radius, length)| Shape::Cylinder { radius, length })
                    }
                    _ => None,
                };
                VisualShape {
                    node: n.id,
                    class: n.class.clone(),
                    geometry,
                    material: n
                        .last_call("setMaterial")
                        .and_then(|c| c.args.first().cloned()),
                    scale: scale_of(n),
                    transparent: n.last_call("setTransparent").is_some(),
                }
            })
            .collect()
    }

    /// All `Light` nodes in file order.
    pub fn lights(&self) -> Vec<Light> {
        self.nodes_of_class("Light")
            .map(|n| Light {
                node: n.id,
                diffuse: rgba(n, "setDiffuse"),
                ambient: rgba(n, "setAmbient"),
                specular: rgba(n, "setSpecular"),
            })
            .collect()
    }
}
