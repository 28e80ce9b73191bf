//! The evaluated scene: an ordered node tree with the method calls made on each node.
//!
//! The tree keeps every node in file order, including classes this crate does
//! not interpret, because the monitor stream addresses nodes purely by position.

mod visual;

pub use visual::{Light, Mesh, VisualShape};

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};

use crate::error::{Location, RsgError};

/// Index of a node in [`Scene::nodes`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct NodeId(pub usize);

/// One method call as it was executed.
#[derive(Debug, Clone, PartialEq)]
pub struct MethodCall {
    /// Method name, e.g. `setAnchor`.
    pub name: String,
    /// Evaluated arguments (variables substituted, `eval`/`join` computed, quotes stripped).
    pub args: Vec<String>,
    /// Where the call is written.
    pub location: Location,
    /// `true` if the call was deferred to the end of its file (non-Transform methods).
    pub deferred: bool,
    /// World pose of the node at the moment the call ran. Methods such as
    /// `setAnchor` and `setAxis` interpret their arguments in this frame.
    pub frame: Isometry3<f64>,
}

impl MethodCall {
    /// Parses argument `i` as a float (strict: the whole string must be a number).
    pub fn f64_arg(&self, i: usize) -> Option<f64> {
        self.args.get(i).and_then(|s| parse_f64(s))
    }

    /// Parses arguments `i..i+3` as a vector.
    pub fn vec3_arg(&self, i: usize) -> Option<Vector3<f64>> {
        Some(Vector3::new(
            self.f64_arg(i)?,
            self.f64_arg(i + 1)?,
            self.f64_arg(i + 2)?,
        ))
    }

    /// Parses argument `i` as a boolean (`true`/`false`, `1`/`0`).
    pub fn bool_arg(&self, i: usize) -> Option<bool> {
        match self.args.get(i).map(String::as_str) {
            Some("true") | Some("1") => Some(true),
            Some("false") | Some("0") => Some(false),
            _ => None,
        }
    }
}

/// Strict float parsing used for method arguments: surrounding blanks are
/// allowed, anything else that is not a number is rejected (not atof's 0).
pub fn parse_f64(s: &str) -> Option<f64> {
    s.trim().parse::<f64>().ok().filter(|v| v.is_finite())
}

/// One node of the scene tree.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneNode {
    /// This node's id.
    pub id: NodeId,
    /// Normalised class name (`TRF` → `Transform`, `oxygen/` prefix dropped).
    pub class: String,
    /// The name given by `setName`, if any.
    pub name: Option<String>,
    /// Parent node (`None` for the root).
    pub parent: Option<NodeId>,
    /// Children in creation order.
    pub children: Vec<NodeId>,
    /// Local transform relative to the parent (identity for non-transform classes).
    pub local: Isometry3<f64>,
    /// Final world transform (computed when evaluation ends).
    pub world: Isometry3<f64>,
    /// Method calls in execution order (immediate and deferred interleaved as they ran).
    pub calls: Vec<MethodCall>,
    /// Where the `(nd ...)` was written; `None` for the root.
    pub origin: Option<Location>,
}

impl SceneNode {
    /// Calls with the given method name, in execution order.
    pub fn calls_named<'a>(&'a self, name: &'a str) -> impl Iterator<Item = &'a MethodCall> + 'a {
        self.calls.iter().filter(move |c| c.name == name)
    }

    /// The last call with the given name (later calls override earlier ones).
    pub fn last_call(&self, name: &str) -> Option<&MethodCall> {
        self.calls.iter().rev().find(|c| c.name == name)
    }

    /// Whether the class is a Transform (has a local pose and is emitted as `TRF`).
    pub fn is_transform(&self) -> bool {
        is_transform_class(&self.class)
    }

    /// World position of the node's origin.
    pub fn world_position(&self) -> Point3<f64> {
        Point3::from(self.world.translation.vector)
    }
}

/// Classes that derive from SimSpark's `Transform`.
pub fn is_transform_class(class: &str) -> bool {
    matches!(class, "Transform" | "AgentAspect" | "Ball" | "Agent")
}

/// Maps a class as written in a file to the name used in the tree.
pub fn normalize_class(written: &str) -> String {
    let base = written
        .strip_prefix("oxygen/")
        .or_else(|| written.strip_prefix("kerosin/"))
        .unwrap_or(written);
    match base {
        "TRF" => "Transform",
        "SMN" => "SingleMatNode",
        "BN" => "BaseNode",
        other => other,
    }
    .to_string()
}

/// A fully evaluated scene.
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    /// All nodes; `nodes[0]` is the root, the node the top-level file was imported into.
    pub nodes: Vec<SceneNode>,
    /// Errors that aborted an import in lenient mode (always empty in strict mode).
    pub diagnostics: Vec<RsgError>,
}

impl Scene {
    /// A scene with only a root node of class `Scene`.
    pub fn new() -> Self {
        Self {
            nodes: vec![SceneNode {
                id: NodeId(0),
                class: "Scene".to_string(),
                name: None,
                parent: None,
                children: Vec::new(),
                local: Isometry3::identity(),
                world: Isometry3::identity(),
                calls: Vec::new(),
                origin: None,
            }],
            diagnostics: Vec::new(),
        }
    }

    /// The root node's id.
    pub fn root(&self) -> NodeId {
        NodeId(0)
    }

    /// A node by id.
    pub fn node(&self, id: NodeId) -> Option<&SceneNode> {
        self.nodes.get(id.0)
    }

    pub(crate) fn node_mut(&mut self, id: NodeId) -> Option<&mut SceneNode> {
        self.nodes.get_mut(id.0)
    }

    /// Adds a child node at the end of `parent`'s children.
    pub(crate) fn add_node(&mut self, parent: NodeId, class: String, origin: Location) -> NodeId {
        let id = NodeId(self.nodes.len());
        self.nodes.push(SceneNode {
            id,
            class,
            name: None,
            parent: Some(parent),
            children: Vec::new(),
            local: Isometry3::identity(),
            world: Isometry3::identity(),
            calls: Vec::new(),
            origin: Some(origin),
        });
        if let Some(p) = self.node_mut(parent) {
            p.children.push(id);
        }
        id
    }

    /// World pose of a node computed from the current local transforms.
    pub fn compute_world(&self, id: NodeId) -> Isometry3<f64> {
        let mut pose = Isometry3::identity();
        let mut cur = Some(id);
        // Bounded by the node count so a corrupted parent chain cannot loop forever.
        for _ in 0..self.nodes.len() {
            let Some(node) = cur.and_then(|c| self.node(c)) else {
                break;
            };
            pose = node.local * pose;
            cur = node.parent;
        }
        pose
    }

    /// Fills in every node's `world` from the local transforms.
    pub(crate) fn update_world(&mut self) {
        // Parents are always created before their children, so one pass in id order works.
        for i in 0..self.nodes.len() {
            let parent_world = self
                .nodes
                .get(i)
                .and_then(|n| n.parent)
                .and_then(|p| self.nodes.get(p.0))
                .map(|p| p.world)
                .unwrap_or_else(Isometry3::identity);
            if let Some(n) = self.nodes.get_mut(i) {
                n.world = parent_world * n.local;
            }
        }
    }

    /// Children of a node, in order.
    pub fn children(&self, id: NodeId) -> impl Iterator<Item = &SceneNode> + '_ {
        self.node(id)
            .map(|n| n.children.as_slice())
            .unwrap_or(&[])
            .iter()
            .filter_map(|c| self.node(*c))
    }

    /// All nodes below `id` (excluding it) in depth-first file order.
    pub fn descendants(&self, id: NodeId) -> Vec<NodeId> {
        let mut out = Vec::new();
        let mut stack: Vec<NodeId> = self
            .node(id)
            .map(|n| n.children.iter().rev().copied().collect())
            .unwrap_or_default();
        while let Some(n) = stack.pop() {
            out.push(n);
            if let Some(node) = self.node(n) {
                stack.extend(node.children.iter().rev().copied());
            }
        }
        out
    }

    /// All nodes of a class in depth-first file order.
    pub fn nodes_of_class<'a>(
        &'a self,
        class: &'a str,
    ) -> impl Iterator<Item = &'a SceneNode> + 'a {
        self.descendants(self.root())
            .into_iter()
            .filter_map(move |id| self.node(id).filter(|n| n.class == class))
    }

    /// Resolves a SimSpark relative path (`../sphereBody`, `../../body/boxBody`,
    /// `/abs/path`) starting at node `from`. Name steps pick the first child with that name.
    pub fn resolve_path(&self, from: NodeId, path: &str) -> Option<NodeId> {
        let mut cur = if path.starts_with('/') {
            self.root()
        } else {
            from
        };
        for part in path.split('/') {
            match part {
                "" | "." => {}
                ".." => cur = self.node(cur)?.parent?,
                name => {
                    cur = self
                        .children(cur)
                        .find(|c| c.name.as_deref() == Some(name))?
                        .id
                }
            }
        }
        Some(cur)
    }

    /// Nearest ancestor (or the node itself) whose class is a Transform.
    pub fn enclosing_transform(&self, id: NodeId) -> Option<NodeId> {
        let mut cur = Some(id);
        for _ in 0..self.nodes.len() {
            let node = self.node(cur?)?;
            if node.is_transform() {
                return Some(node.id);
            }
            cur = node.parent;
        }
        None
    }

    /// Nearest ancestor (excluding the node) whose class is a Transform.
    pub fn parent_transform(&self, id: NodeId) -> Option<NodeId> {
        self.enclosing_transform(self.node(id)?.parent?)
    }
}

impl Default for Scene {
    fn default() -> Self {
        Self::new()
    }
}

/// Builds a rotation from SimSpark's `setLocalRotation rx ry rz` (degrees, Rx·Ry·Rz).
pub fn rotation_from_degrees(rx: f64, ry: f64, rz: f64) -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(&Vector3::x_axis(), rx.to_radians())
        * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), ry.to_radians())
        * UnitQuaternion::from_axis_angle(&Vector3::z_axis(), rz.to_radians())
}

/// Replaces the translation of a pose.
pub(crate) fn with_translation(pose: &Isometry3<f64>, t: Vector3<f64>) -> Isometry3<f64> {
    Isometry3::from_parts(Translation3::from(t), pose.rotation)
}
