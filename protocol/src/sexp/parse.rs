//! The s-expression parser: a byte-class table for atoms and separators, nom for quoted
//! strings, an explicit stack for the nesting.
//!
//! Nesting is tracked on a fixed stack rather than by recursion so that no input, however
//! deep, can overflow the thread's stack; depth is capped ([`MAX_DEPTH`]) because nothing
//! SimSpark speaks goes past a handful of levels.

use nom::IResult;
use nom::Parser;
use nom::branch::alt;
use nom::bytes::complete::{tag, take, take_till1};
use nom::combinator::recognize;
use nom::multi::many0_count;
use nom::sequence::delimited;

use super::{Document, Kind, Node};
use crate::error::{ErrorKind, ParseError};

/// The deepest nesting of lists the parser accepts.
pub const MAX_DEPTH: usize = 64;

/// Byte classes: SimSpark's separators, the three delimiters, and atom bytes. NUL counts as a
/// separator: SimSpark terminates messages with it internally and some old agents send one,
/// so it must not end up inside an atom. Bytes of multi-byte UTF-8 characters are atom bytes.
const SPACE: u8 = 1;
const DELIMITER: u8 = 2;

const CLASS: [u8; 256] = {
    let mut table = [0u8; 256];
    let spaces = [b' ', b'\t', b'\n', b'\r', 0x0b, 0x0c, 0];
    let mut i = 0;
    while i < spaces.len() {
        table[spaces[i] as usize] = SPACE | DELIMITER;
        i += 1;
    }
    table[b'(' as usize] = DELIMITER;
    table[b')' as usize] = DELIMITER;
    table[b'"' as usize] = DELIMITER;
    table
};

/// Whether `b` can be part of an atom (neither a separator nor a delimiter); the fast perception
/// parser uses the same rule so that both parsers split atoms at the same bytes.
#[inline(always)]
pub(crate) fn is_atom_byte(b: u8) -> bool {
    CLASS[b as usize] & DELIMITER == 0
}

/// A double-quoted string; a backslash escapes the next byte. Returns the raw contents.
fn quoted(input: &[u8]) -> IResult<&[u8], &[u8]> {
    delimited(
        tag(&b"\""[..]),
        recognize(many0_count(alt((
            take_till1(|b: u8| b == b'"' || b == b'\\'),
            recognize((tag(&b"\\"[..]), take(1usize))),
        )))),
        tag(&b"\""[..]),
    )
    .parse(input)
}

/// Parses a whole message: any number of top-level expressions.
///
/// One pass over the bytes with the class table deciding each step: separators are skipped,
/// an atom runs to the next separator or delimiter, parentheses open and close lists on a
/// fixed stack of [`MAX_DEPTH`] entries (no allocation), and a quoted string goes to nom.
pub fn parse_document(src: &str) -> Result<Document<'_>, ParseError> {
    if u32::try_from(src.len()).is_err() {
        return Err(ParseError::new(0, ErrorKind::TooLong));
    }
    // A perception has about one node per three bytes; one allocation in the common case.
    let mut nodes: Vec<Node> = Vec::with_capacity(src.len() / 3 + 8);
    let mut open = [0u32; MAX_DEPTH];
    let mut depth = 0;
    let bytes = src.as_bytes();
    let mut i = 0;
    while let Some(&b) = bytes.get(i) {
        match b {
            b'(' => {
                let Some(slot) = open.get_mut(depth) else {
                    return Err(ParseError::new(i, ErrorKind::TooDeep(MAX_DEPTH)));
                };
                *slot = nodes.len() as u32;
                depth += 1;
                nodes.push(Node {
                    offset: i as u32,
                    len: 0,
                    end: 0,
                    kind: Kind::List,
                });
                i += 1;
            }
            b')' => {
                let Some(start) = depth.checked_sub(1).and_then(|d| open.get(d)) else {
                    return Err(ParseError::new(i, ErrorKind::UnexpectedClose));
                };
                let end = nodes.len() as u32;
                if let Some(node) = nodes.get_mut(*start as usize) {
                    node.end = end;
                    node.len = i as u32 + 1 - node.offset;
                }
                depth -= 1;
                i += 1;
            }
            b'"' => match bytes.get(i..).map(quoted) {
                Some(Ok((rest, content))) => {
                    push_leaf(&mut nodes, i + 1, content.len(), Kind::Quoted);
                    i = bytes.len() - rest.len();
                }
                _ => return Err(ParseError::new(i, ErrorKind::UnclosedString)),
            },
            _ if CLASS[b as usize] & SPACE != 0 => i += 1,
            _ => {
                let start = i;
                i += 1;
                while bytes.get(i).is_some_and(|&b| is_atom_byte(b)) {
                    i += 1;
                }
                push_leaf(&mut nodes, start, i - start, Kind::Atom);
            }
        }
    }
    if depth > 0 {
        let offset = nodes.get(open[0] as usize).map_or(0, |n| n.offset as usize);
        return Err(ParseError::new(offset, ErrorKind::Unclosed));
    }
    Ok(Document { src, nodes })
}

fn push_leaf(nodes: &mut Vec<Node>, offset: usize, len: usize, kind: Kind) {
    let end = nodes.len() as u32 + 1;
    nodes.push(Node {
        offset: offset as u32,
        len: len as u32,
        end,
        kind,
    });
}
