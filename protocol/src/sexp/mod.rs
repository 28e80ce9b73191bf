//! S-expressions as SimSpark writes and reads them (facts sheet §1.3).
//!
//! A message is a sequence of top-level expressions with no separator between them:
//! `(time (now 1.00))(GS (t 0.00) (pm BeforeKickOff))`. An expression is an atom (any run of
//! characters other than whitespace, parentheses and `"`), a double-quoted string, or a list.
//!
//! Parsing gives a [`Document`]: a flat tape of nodes that borrows its text from the input, so
//! a whole perception parses with one allocation. [`Expr`] is a cheap view into it for typed
//! decoders. [`Sexp`] is an owned tree for building and inspecting messages generically.

mod parse;
mod write;

pub use parse::MAX_DEPTH;
pub(crate) use parse::is_atom_byte;
pub use write::{is_plain_atom, write_message};

use crate::error::{ErrorKind, Found, ParseError};

/// A parsed message: every expression of one frame, borrowed from the frame's text.
#[derive(Debug, Clone)]
pub struct Document<'a> {
    src: &'a str,
    nodes: Vec<Node>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    List,
    Atom,
    Quoted,
}

/// One entry of the tape, 16 bytes. `offset..offset + len` is the node's source: a list with
/// its parentheses, an atom, or a quoted string's content (its opening quote is at `offset - 1`).
/// A list's `end` is the index just past its last descendant, so siblings are found by
/// jumping, never by searching.
#[derive(Debug, Clone, Copy)]
struct Node {
    offset: u32,
    len: u32,
    end: u32,
    kind: Kind,
}

impl<'a> Document<'a> {
    /// Parses a message from bytes. Non-UTF-8 input is an error at the first bad byte.
    pub fn parse_bytes(bytes: &'a [u8]) -> Result<Self, ParseError> {
        match std::str::from_utf8(bytes) {
            Ok(text) => Self::parse(text),
            Err(e) => Err(ParseError::new(e.valid_up_to(), ErrorKind::InvalidUtf8)),
        }
    }

    /// Parses a message.
    pub fn parse(text: &'a str) -> Result<Self, ParseError> {
        parse::parse_document(text)
    }

    /// Parses the complete top-level expressions before the first syntax error, and returns
    /// that error (`None` if the whole message parsed), as SimSpark's incremental parser takes
    /// in the expressions before a broken one and stops there.
    pub fn parse_leading(bytes: &'a [u8]) -> (Self, Option<ParseError>) {
        let mut end = bytes.len();
        let mut first = None;
        loop {
            match Self::parse_bytes(&bytes[..end]) {
                Ok(doc) => return (doc, first),
                Err(e) => {
                    // Every error lies inside the expression it breaks, or at its start (an
                    // unclosed list is reported at its outermost `(`): cutting there leaves
                    // the expressions before it, after at most a few rounds.
                    end = e.offset.min(end.saturating_sub(1));
                    first.get_or_insert(e);
                }
            }
        }
    }

    /// The text the document was parsed from.
    pub fn source(&self) -> &'a str {
        self.src
    }

    /// The top-level expressions, in order.
    pub fn roots(&self) -> Items<'_, 'a> {
        Items {
            doc: self,
            next: 0,
            end: self.nodes.len() as u32,
        }
    }

    /// Copies the whole document into owned trees.
    pub fn to_sexps(&self) -> Vec<Sexp> {
        self.roots().map(|e| e.to_sexp()).collect()
    }
}

/// A view of one expression inside a [`Document`].
#[derive(Clone, Copy)]
pub struct Expr<'d, 'a> {
    doc: &'d Document<'a>,
    index: u32,
}

impl<'d, 'a> Expr<'d, 'a> {
    fn node(&self) -> Node {
        // Views are only made from indices inside the tape.
        self.doc.nodes[self.index as usize]
    }

    fn slice(&self, start: u32, len: u32) -> &'a str {
        let start = start as usize;
        self.doc.src.get(start..start + len as usize).unwrap_or("")
    }

    /// Byte offset of the expression in the message (of the opening quote for a quoted string).
    pub fn offset(&self) -> usize {
        let node = self.node();
        match node.kind {
            Kind::Quoted => node.offset as usize - 1,
            _ => node.offset as usize,
        }
    }

    /// Whether the expression is a list.
    pub fn is_list(&self) -> bool {
        self.node().kind == Kind::List
    }

    /// Whether the expression is a double-quoted string.
    pub fn is_quoted(&self) -> bool {
        self.node().kind == Kind::Quoted
    }

    /// The text of a bare atom; `None` for a list or a quoted string.
    ///
    /// Typed decoders read names, numbers and messages only from bare atoms: a quoted string
    /// could hold spaces or parentheses that SimSpark's atoms cannot, and would not survive
    /// being written back as an atom.
    pub fn atom(&self) -> Option<&'a str> {
        let node = self.node();
        (node.kind == Kind::Atom).then(|| self.slice(node.offset, node.len))
    }

    /// The raw contents of a double-quoted string (escapes kept); `None` otherwise.
    pub fn string(&self) -> Option<&'a str> {
        let node = self.node();
        (node.kind == Kind::Quoted).then(|| self.slice(node.offset, node.len))
    }

    /// The items of a list; nothing for an atom.
    pub fn items(&self) -> Items<'d, 'a> {
        let node = self.node();
        if node.kind == Kind::List {
            Items {
                doc: self.doc,
                next: self.index + 1,
                end: node.end,
            }
        } else {
            Items {
                doc: self.doc,
                next: 0,
                end: 0,
            }
        }
    }

    /// The first item of a list if it is a bare atom: the predicate's name.
    pub fn head(&self) -> Option<&'a str> {
        self.items().next().and_then(|e| e.atom())
    }

    /// The items of a list after its head.
    pub fn args(&self) -> Items<'d, 'a> {
        let mut items = self.items();
        items.next();
        items
    }

    /// The source text this expression spans (a list with its parentheses, a quoted string
    /// with its quotes).
    pub fn text(&self) -> &'a str {
        let node = self.node();
        match node.kind {
            Kind::Atom | Kind::List => self.slice(node.offset, node.len),
            Kind::Quoted => self.slice(node.offset - 1, node.len + 2),
        }
    }

    /// Copies the expression into an owned tree.
    pub fn to_sexp(&self) -> Sexp {
        let node = self.node();
        match node.kind {
            Kind::Atom => Sexp::Atom(self.slice(node.offset, node.len).to_owned()),
            Kind::Quoted => Sexp::Quoted(self.slice(node.offset, node.len).to_owned()),
            // Depth is bounded by the parser's MAX_DEPTH, so this recursion is too.
            Kind::List => Sexp::List(self.items().map(|e| e.to_sexp()).collect()),
        }
    }

    /// An error located at this expression.
    pub fn error(&self, kind: ErrorKind) -> ParseError {
        ParseError::new(self.offset(), kind)
    }

    /// An "expected ..., found ..." error at this expression.
    pub fn expected(&self, expected: &'static str) -> ParseError {
        self.error(ErrorKind::Expected {
            expected,
            found: Found::new(self.text()),
        })
    }
}

impl std::fmt::Debug for Expr<'_, '_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Expr@{}({})", self.offset(), self.text())
    }
}

/// Iterator over sibling expressions.
#[derive(Clone)]
pub struct Items<'d, 'a> {
    doc: &'d Document<'a>,
    next: u32,
    end: u32,
}

impl<'d, 'a> Iterator for Items<'d, 'a> {
    type Item = Expr<'d, 'a>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.next >= self.end {
            return None;
        }
        let index = self.next;
        self.next = self.doc.nodes.get(index as usize)?.end.max(index + 1);
        Some(Expr {
            doc: self.doc,
            index,
        })
    }
}

/// An owned s-expression.
///
/// `Display` writes SimSpark's layout: items of a list separated by one space, quoted strings
/// in double quotes, exactly as they were read.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum Sexp {
    /// A bare atom.
    Atom(String),
    /// A double-quoted string, stored as written between the quotes (escapes kept).
    Quoted(String),
    /// A list.
    List(Vec<Sexp>),
}

impl Sexp {
    /// Parses every top-level expression of a message.
    pub fn parse_message(text: &str) -> Result<Vec<Sexp>, ParseError> {
        Ok(Document::parse(text)?.to_sexps())
    }

    /// A list whose head is the atom `name`.
    pub fn predicate(name: &str, args: impl IntoIterator<Item = Sexp>) -> Sexp {
        let mut items = vec![Sexp::Atom(name.to_owned())];
        items.extend(args);
        Sexp::List(items)
    }

    /// An atom.
    pub fn atom(text: impl Into<String>) -> Sexp {
        Sexp::Atom(text.into())
    }

    /// The text of a bare atom.
    pub fn as_atom(&self) -> Option<&str> {
        match self {
            Sexp::Atom(s) => Some(s),
            _ => None,
        }
    }

    /// The items of a list.
    pub fn as_list(&self) -> Option<&[Sexp]> {
        match self {
            Sexp::List(items) => Some(items),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests;
