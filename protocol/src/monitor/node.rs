//! Scene nodes of a full state (`RSG`), parsed and written in SimSpark's exact layout.
//!
//! SimSpark builds each node's text with a string stream: the kind tag, then each attribute
//! with a leading space, except `(resetMaterials ...)`, which is appended without one; children
//! follow with no separator. That is where the irregular spacing of §6.1 comes from, and the
//! writers below follow the same rules.

use std::fmt::Write as _;

use crate::error::ParseError;
use crate::sexp::{Expr, Items, Sexp};

use super::matrix::Matrix4;
use super::util::{
    bare, expect_named, flag, no_args, number, numbers, take_named, write_list_g6, write_numbers,
};

/// A node of a full scene: what it is, and the nodes below it.
#[derive(Debug, Clone, PartialEq)]
pub struct Node {
    /// The node's kind and attributes.
    pub kind: NodeKind,
    /// Child nodes, in order (partial updates address them by index).
    pub children: Vec<Node>,
}

/// The kinds of scene node SimSpark emits.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum NodeKind {
    /// `(nd TRF (SLT m0 ... m15) ...)`: a transform relative to the parent transform.
    Transform(Matrix4),
    /// `(nd Light (setDiffuse ..) (setAmbient ..) (setSpecular ..) ...)`.
    Light(Light),
    /// `(nd StaticMesh ...)`: a mesh, usually an obj file, with a material list.
    StaticMesh(StaticMesh),
    /// `(nd SMN ...)`: a single-material shape (box, sphere, capsule, cylinder).
    Shape(Shape),
    /// A node this crate does not recognise: every item after `nd` that is not a child
    /// `(nd ...)`, kept as written; written back as `(nd` + ` item` for each + children.
    Other(Vec<Sexp>),
}

/// A light's colours, each `[r, g, b, a]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Light {
    /// `setDiffuse`.
    pub diffuse: [f64; 4],
    /// `setAmbient`.
    pub ambient: [f64; 4],
    /// `setSpecular`.
    pub specular: [f64; 4],
}

/// What a mesh node loads: `(load NAME PARAMS...)`.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum MeshLoad {
    /// `StdUnitBox` (extents come from the scale).
    UnitBox,
    /// `StdUnitSphere` (the radius comes from the scale).
    UnitSphere,
    /// `StdCapsule R L`.
    Capsule {
        /// Radius.
        radius: f64,
        /// Length of the cylindrical part.
        length: f64,
    },
    /// `StdUnitCylinder R L`.
    Cylinder {
        /// Radius.
        radius: f64,
        /// Length.
        length: f64,
    },
    /// A mesh file (`models/naobody0.obj`) or any other generator, with its parameters as
    /// written. SimSpark's mesh parameters are an untyped list, so they stay text.
    Named {
        /// The mesh name or path.
        name: String,
        /// Parameters after the name.
        params: Vec<String>,
    },
}

impl MeshLoad {
    /// The name after `load`.
    pub fn name(&self) -> &str {
        match self {
            MeshLoad::UnitBox => "StdUnitBox",
            MeshLoad::UnitSphere => "StdUnitSphere",
            MeshLoad::Capsule { .. } => "StdCapsule",
            MeshLoad::Cylinder { .. } => "StdUnitCylinder",
            MeshLoad::Named { name, .. } => name,
        }
    }

    fn parse(list: Expr<'_, '_>) -> Result<MeshLoad, ParseError> {
        let mut args = list.args();
        let name = bare(
            crate::decode::next(&mut args, list, "mesh name")?,
            "mesh name",
        )?;
        let rest: Vec<Expr<'_, '_>> = args.collect();
        let two = |what| -> Result<Option<(f64, f64)>, ParseError> {
            match rest.as_slice() {
                [r, l] => Ok(Some((number(*r, what)?, number(*l, what)?))),
                _ => Ok(None),
            }
        };
        let typed =
            match name {
                "StdUnitBox" if rest.is_empty() => Some(MeshLoad::UnitBox),
                "StdUnitSphere" if rest.is_empty() => Some(MeshLoad::UnitSphere),
                "StdCapsule" => two("capsule size")?
                    .map(|(radius, length)| MeshLoad::Capsule { radius, length }),
                "StdUnitCylinder" => two("cylinder size")?
                    .map(|(radius, length)| MeshLoad::Cylinder { radius, length }),
                _ => None,
            };
        match typed {
            Some(load) => Ok(load),
            None => Ok(MeshLoad::Named {
                name: name.to_owned(),
                params: rest
                    .iter()
                    .map(|p| bare(*p, "mesh parameter").map(str::to_owned))
                    .collect::<Result<_, _>>()?,
            }),
        }
    }

    fn write(&self, out: &mut String) {
        out.push_str("(load ");
        out.push_str(self.name());
        match self {
            MeshLoad::Capsule { radius, length } | MeshLoad::Cylinder { radius, length } => {
                write_numbers(out, &[*radius, *length]);
            }
            MeshLoad::Named { params, .. } => {
                for p in params {
                    out.push(' ');
                    out.push_str(p);
                }
            }
            MeshLoad::UnitBox | MeshLoad::UnitSphere => {}
        }
        out.push(')');
    }
}

/// The attributes every mesh node has.
#[derive(Debug, Clone, PartialEq)]
pub struct Mesh {
    /// `(setVisible 1|0)`.
    pub visible: bool,
    /// `(setTransparent)` present.
    pub transparent: bool,
    /// `(load ...)`.
    pub load: MeshLoad,
    /// `(sSc SX SY SZ)`.
    pub scale: [f64; 3],
}

/// `(nd StaticMesh ...)`.
#[derive(Debug, Clone, PartialEq)]
pub struct StaticMesh {
    /// Visibility, transparency, mesh and scale.
    pub mesh: Mesh,
    /// `(resetMaterials M1 M2 ...)`; empty when absent (SimSpark omits an empty list).
    pub materials: Vec<String>,
}

/// `(nd SMN ...)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Shape {
    /// Visibility, transparency, shape and scale.
    pub mesh: Mesh,
    /// `(sMat MATERIAL)`, absent when the shape has no material.
    pub material: Option<String>,
}

impl Node {
    /// A node without children.
    pub fn new(kind: NodeKind) -> Node {
        Node {
            kind,
            children: Vec::new(),
        }
    }

    /// The materials of a mesh or shape node (nothing for other kinds).
    pub fn materials(&self) -> impl Iterator<Item = &str> {
        let list: &[String] = match &self.kind {
            NodeKind::StaticMesh(m) => &m.materials,
            NodeKind::Shape(s) => s.material.as_slice(),
            _ => &[],
        };
        list.iter().map(String::as_str)
    }

    /// The local transform, if this is a transform node.
    pub fn transform(&self) -> Option<&Matrix4> {
        match &self.kind {
            NodeKind::Transform(m) => Some(m),
            _ => None,
        }
    }

    /// Parses one `(nd ...)` of a full state. An unknown kind becomes [`NodeKind::Other`]; a
    /// known kind whose attributes do not follow SimSpark's grammar is an error.
    pub fn parse(e: Expr<'_, '_>) -> Result<Node, ParseError> {
        if e.head() != Some("nd") {
            return Err(e.expected("(nd ...)"));
        }
        let mut items = e.args();
        let mut probe = items.clone();
        let tag = probe
            .next()
            .filter(|t| !t.is_quoted())
            .and_then(|t| t.atom());
        let kind = match tag {
            Some("TRF") => {
                items = probe;
                let slt = expect_named(&mut items, e, "SLT")?;
                NodeKind::Transform(Matrix4(numbers::<16>(slt, "SLT matrix element")?))
            }
            Some("Light") => {
                items = probe;
                let mut colour = |name| {
                    expect_named(&mut items, e, name).and_then(|l| numbers::<4>(l, "colour"))
                };
                NodeKind::Light(Light {
                    diffuse: colour("setDiffuse")?,
                    ambient: colour("setAmbient")?,
                    specular: colour("setSpecular")?,
                })
            }
            Some("StaticMesh") => {
                items = probe;
                let mesh = parse_mesh(&mut items, e)?;
                let materials = match take_named(&mut items, "resetMaterials") {
                    Some(list) => list
                        .args()
                        .map(|m| bare(m, "material name").map(str::to_owned))
                        .collect::<Result<_, _>>()?,
                    None => Vec::new(),
                };
                NodeKind::StaticMesh(StaticMesh { mesh, materials })
            }
            Some("SMN") => {
                items = probe;
                let mesh = parse_mesh(&mut items, e)?;
                let material = match take_named(&mut items, "sMat") {
                    Some(list) => Some(
                        bare(super::util::single(list, "material name")?, "material name")?
                            .to_owned(),
                    ),
                    None => None,
                };
                NodeKind::Shape(Shape { mesh, material })
            }
            _ => NodeKind::Other(
                items
                    .clone()
                    .take_while(|i| i.head() != Some("nd"))
                    .map(|i| i.to_sexp())
                    .collect(),
            ),
        };
        if let NodeKind::Other(attrs) = &kind {
            for _ in 0..attrs.len() {
                items.next();
            }
        }
        Ok(Node {
            kind,
            children: parse_children(items)?,
        })
    }

    /// Appends the node in SimSpark's full-state layout.
    pub fn write(&self, out: &mut String) {
        match &self.kind {
            NodeKind::Transform(m) => {
                out.push_str("(nd TRF ");
                write_list_g6(out, "SLT", &m.0);
            }
            NodeKind::Light(light) => {
                out.push_str("(nd Light ");
                write_list_g6(out, "setDiffuse", &light.diffuse);
                out.push(' ');
                write_list_g6(out, "setAmbient", &light.ambient);
                out.push(' ');
                write_list_g6(out, "setSpecular", &light.specular);
            }
            NodeKind::StaticMesh(m) => {
                out.push_str("(nd StaticMesh");
                write_mesh(out, &m.mesh);
                if !m.materials.is_empty() {
                    out.push_str("(resetMaterials");
                    for name in &m.materials {
                        out.push(' ');
                        out.push_str(name);
                    }
                    out.push(')');
                }
            }
            NodeKind::Shape(s) => {
                out.push_str("(nd SMN");
                write_mesh(out, &s.mesh);
                if let Some(name) = &s.material {
                    out.push_str(" (sMat ");
                    out.push_str(name);
                    out.push(')');
                }
            }
            NodeKind::Other(attrs) => {
                out.push_str("(nd");
                for attr in attrs {
                    let _ = write!(out, " {attr}");
                }
            }
        }
        for child in &self.children {
            // Depth is bounded by the s-expression parser for parsed scenes.
            child.write(out);
        }
        out.push(')');
    }
}

/// Parses `(setVisible v) [(setTransparent)] (load ...) (sSc x y z)`.
fn parse_mesh<'d, 'a>(items: &mut Items<'d, 'a>, at: Expr<'d, 'a>) -> Result<Mesh, ParseError> {
    let visible = expect_named(items, at, "setVisible")?;
    let visible = flag(
        super::util::single(visible, "visibility")?,
        "visibility 0 or 1",
    )?;
    let transparent = match take_named(items, "setTransparent") {
        Some(list) => {
            no_args(list)?;
            true
        }
        None => false,
    };
    let load = MeshLoad::parse(expect_named(items, at, "load")?)?;
    let scale = numbers::<3>(expect_named(items, at, "sSc")?, "scale")?;
    Ok(Mesh {
        visible,
        transparent,
        load,
        scale,
    })
}

fn write_mesh(out: &mut String, mesh: &Mesh) {
    out.push_str(" (setVisible ");
    out.push(if mesh.visible { '1' } else { '0' });
    out.push(')');
    if mesh.transparent {
        out.push_str(" (setTransparent)");
    }
    out.push(' ');
    mesh.load.write(out);
    out.push_str(" (sSc");
    write_numbers(out, &mesh.scale);
    out.push(')');
}

/// Parses the remaining items of a node, which must all be `(nd ...)` children.
fn parse_children(items: Items<'_, '_>) -> Result<Vec<Node>, ParseError> {
    // Recursion depth is bounded by the s-expression parser's MAX_DEPTH.
    items.map(Node::parse).collect()
}

/// Parses the scene list of a full state: `((nd ...)(nd ...)...)`.
pub(crate) fn parse_scene(list: Expr<'_, '_>) -> Result<Vec<Node>, ParseError> {
    if !list.is_list() {
        return Err(list.expected("scene list"));
    }
    parse_children(list.items())
}

/// Writes a scene list.
pub(crate) fn write_scene(out: &mut String, nodes: &[Node]) {
    out.push('(');
    for node in nodes {
        node.write(out);
    }
    out.push(')');
}
