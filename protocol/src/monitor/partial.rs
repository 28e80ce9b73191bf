//! Scene nodes of a partial update (`RDS`): only what changed, matched to the last full
//! state purely by position.

use std::fmt::Write as _;

use crate::error::ParseError;
use crate::sexp::{Expr, Sexp};

use super::matrix::Matrix4;
use super::util::{flag, numbers, single, take_named, write_list_g6};

/// A node of a partial update. It stands for the same-index node of the last full state.
#[derive(Debug, Clone, PartialEq)]
pub struct PartialNode {
    /// What changed in this node.
    pub kind: PartialKind,
    /// Updates for the node's children, one per child of the full node.
    pub children: Vec<PartialNode>,
}

/// What a partial node carries.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum PartialKind {
    /// `(nd [ (SLT m0 ... m15)] ...)`: a transform, with its new local matrix if it moved by
    /// more than 0.005 in any element. A light's partial form is the same bare `(nd ...)`.
    Transform(Option<Matrix4>),
    /// `(nd StaticMesh[ (setVisible v)])`.
    StaticMesh {
        /// The new visibility, if it was toggled.
        visible: Option<bool>,
    },
    /// `(nd SMN[ (setVisible v)])`.
    Shape {
        /// The new visibility, if it was toggled.
        visible: Option<bool>,
    },
    /// A form this crate does not recognise: the items before the children, as written.
    Other(Vec<Sexp>),
}

impl PartialNode {
    /// A partial node that changes nothing (`(nd)` plus children).
    pub fn unchanged(children: Vec<PartialNode>) -> PartialNode {
        PartialNode {
            kind: PartialKind::Transform(None),
            children,
        }
    }

    /// Parses one `(nd ...)` of a partial update.
    pub fn parse(e: Expr<'_, '_>) -> Result<PartialNode, ParseError> {
        if e.head() != Some("nd") {
            return Err(e.expected("(nd ...)"));
        }
        let mut items = e.args();
        let mut probe = items.clone();
        let first = probe.next();
        let tag = first.filter(|t| !t.is_quoted()).and_then(|t| t.atom());
        let kind = match (tag, first) {
            (Some(tag @ ("StaticMesh" | "SMN")), _) => {
                items = probe;
                let visible = match take_named(&mut items, "setVisible") {
                    Some(list) => Some(flag(single(list, "visibility")?, "visibility 0 or 1")?),
                    None => None,
                };
                if tag == "SMN" {
                    PartialKind::Shape { visible }
                } else {
                    PartialKind::StaticMesh { visible }
                }
            }
            (None, Some(list)) if list.head() == Some("SLT") => {
                items = probe;
                PartialKind::Transform(Some(Matrix4(numbers::<16>(list, "SLT matrix element")?)))
            }
            (None, None) => PartialKind::Transform(None),
            (None, Some(list)) if list.head() == Some("nd") => PartialKind::Transform(None),
            _ => {
                let attrs: Vec<Sexp> = items
                    .clone()
                    .take_while(|i| i.head() != Some("nd"))
                    .map(|i| i.to_sexp())
                    .collect();
                for _ in 0..attrs.len() {
                    items.next();
                }
                PartialKind::Other(attrs)
            }
        };
        // Recursion depth is bounded by the s-expression parser's MAX_DEPTH.
        let children = items.map(PartialNode::parse).collect::<Result<_, _>>()?;
        Ok(PartialNode { kind, children })
    }

    /// Appends the node in SimSpark's partial layout.
    pub fn write(&self, out: &mut String) {
        out.push_str("(nd");
        match &self.kind {
            PartialKind::Transform(None) => {}
            PartialKind::Transform(Some(m)) => {
                out.push(' ');
                write_list_g6(out, "SLT", &m.0);
            }
            PartialKind::StaticMesh { visible } | PartialKind::Shape { visible } => {
                out.push_str(if matches!(self.kind, PartialKind::Shape { .. }) {
                    " SMN"
                } else {
                    " StaticMesh"
                });
                if let Some(v) = visible {
                    out.push_str(if *v {
                        " (setVisible 1)"
                    } else {
                        " (setVisible 0)"
                    });
                }
            }
            PartialKind::Other(attrs) => {
                for attr in attrs {
                    let _ = write!(out, " {attr}");
                }
            }
        }
        for child in &self.children {
            child.write(out);
        }
        out.push(')');
    }
}

/// Parses the scene list of a partial update.
pub(crate) fn parse_scene(list: Expr<'_, '_>) -> Result<Vec<PartialNode>, ParseError> {
    if !list.is_list() {
        return Err(list.expected("scene list"));
    }
    list.items().map(PartialNode::parse).collect()
}

/// Writes a partial scene list.
pub(crate) fn write_scene(out: &mut String, nodes: &[PartialNode]) {
    out.push('(');
    for node in nodes {
        node.write(out);
    }
    out.push(')');
}
