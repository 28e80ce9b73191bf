//! RubySceneGraph syntax: the tree of atoms and lists read from a `.rsg` file.
//!
//! The parser never evaluates anything; it only checks the header and the
//! parenthesis structure, and remembers where every item started so that the
//! evaluator can point at the offending spot.

mod parser;

pub use parser::{parse, parse_bytes, parse_named};

use serde::Serialize;
use thiserror::Error;

/// Where an item starts in its source text (1-based line and column, 0-based byte offset).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct Span {
    /// 1-based line number.
    pub line: u32,
    /// 1-based column, counted in characters.
    pub column: u32,
    /// 0-based byte offset into the source.
    pub offset: usize,
}

/// One syntax item with its position.
#[derive(Debug, Clone, PartialEq)]
pub struct Item {
    /// What the item is.
    pub kind: ItemKind,
    /// Where the item starts.
    pub span: Span,
}

/// The kinds of syntax items.
#[derive(Debug, Clone, PartialEq)]
pub enum ItemKind {
    /// A bare atom such as `nd`, `$type`, `0.055`, `-1*`.
    Atom(String),
    /// A single-quoted atom such as `'models/skybox.obj'`; the quotes are stripped.
    Quoted(String),
    /// A double-quoted string such as `"NaoType["`; the quotes are stripped.
    Str(String),
    /// A parenthesised list.
    List(Vec<Item>),
}

impl Item {
    /// The text of an atom, quoted atom or string; `None` for a list.
    pub fn text(&self) -> Option<&str> {
        match &self.kind {
            ItemKind::Atom(s) | ItemKind::Quoted(s) | ItemKind::Str(s) => Some(s),
            ItemKind::List(_) => None,
        }
    }

    /// The text of a bare atom only (not quoted, not a string).
    pub fn atom(&self) -> Option<&str> {
        match &self.kind {
            ItemKind::Atom(s) => Some(s),
            _ => None,
        }
    }

    /// The elements of a list; `None` for anything else.
    pub fn list(&self) -> Option<&[Item]> {
        match &self.kind {
            ItemKind::List(v) => Some(v),
            _ => None,
        }
    }
}

/// Which header a file started with.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Header {
    /// `(RSG 0 1)`.
    Rsg,
    /// `(RubySceneGraph 0 1)`.
    RubySceneGraph,
}

/// A parsed `.rsg` file: its header and its single body list.
#[derive(Debug, Clone, PartialEq)]
pub struct SyntaxTree {
    /// The file name used in error messages (`<input>` when parsed from a string).
    pub file: String,
    /// The header form.
    pub header: Header,
    /// The statements of the body list, in file order.
    pub body: Vec<Item>,
    /// Where the body list's opening parenthesis is.
    pub body_span: Span,
}

/// What went wrong while parsing.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum ParseErrorKind {
    /// A `(` that is never closed; the position is that of the `(`.
    #[error("unbalanced parentheses: this '(' is never closed")]
    UnclosedParen,
    /// A `)` without a matching `(`.
    #[error("unbalanced parentheses: unexpected ')'")]
    UnexpectedCloseParen,
    /// The file does not start with `(RSG 0 1)` or `(RubySceneGraph 0 1)`.
    #[error("bad header: expected (RSG 0 1) or (RubySceneGraph 0 1), found {found}")]
    BadHeader {
        /// A short rendering of what was found instead.
        found: String,
    },
    /// The input ended where more was required (no body list, unterminated quote).
    #[error("unexpected end of input: {expected}")]
    UnexpectedEnd {
        /// What the parser was looking for.
        expected: String,
    },
    /// Something other than a list where the body list was expected.
    #[error("expected the body list '(' after the header, found {found}")]
    ExpectedBody {
        /// A short rendering of what was found instead.
        found: String,
    },
    /// The input is not valid UTF-8.
    #[error("input is not valid UTF-8 (first bad byte at offset {offset})")]
    InvalidUtf8 {
        /// Byte offset of the first invalid byte.
        offset: usize,
    },
    /// Lists nest deeper than [`MAX_DEPTH`].
    #[error("lists nest deeper than {max} levels")]
    TooDeep {
        /// The limit.
        max: usize,
    },
}

/// A parse failure, naming the file, line and column.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error("{file}:{line}:{column}: {kind}")]
pub struct ParseError {
    /// The file name given to the parser.
    pub file: String,
    /// 1-based line.
    pub line: u32,
    /// 1-based column.
    pub column: u32,
    /// What went wrong.
    pub kind: ParseErrorKind,
}

/// Deepest list nesting accepted. Deeper input is rejected rather than risking
/// the stack in the evaluator (and in the recursive drop of the tree).
pub const MAX_DEPTH: usize = 128;
