//! The s-expression parser: nom for the tokens, an explicit stack for the nesting.
//!
//! Nesting is tracked on a heap stack rather than by recursion so that no input, however deep,
//! can overflow the thread's stack; depth is still capped ([`MAX_DEPTH`]) because nothing
//! SimSpark speaks goes past a handful of levels.

use nom::IResult;
use nom::Parser;
use nom::branch::alt;
use nom::bytes::complete::{tag, take, take_till1, take_while};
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

fn spaces(input: &[u8]) -> IResult<&[u8], &[u8]> {
    take_while(|b: u8| CLASS[b as usize] & SPACE != 0)(input)
}

fn atom(input: &[u8]) -> IResult<&[u8], &[u8]> {
    take_till1(|b: u8| CLASS[b as usize] & DELIMITER != 0)(input)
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
pub fn parse_document(src: &str) -> Result<Document<'_>, ParseError> {
    if u32::try_from(src.len()).is_err() {
        return Err(ParseError::new(0, ErrorKind::TooLong));
    }
    // A perception has about one node per three bytes; one allocation in the common case.
    let mut nodes: Vec<Node> = Vec::with_capacity(src.len() / 3 + 8);
    let mut open: Vec<u32> = Vec::new();
    let bytes = src.as_bytes();
    let mut rest = bytes;
    loop {
        // Single spaces separate almost every token; skip one without a parser call.
        if let [b' ', tail @ ..] = rest {
            rest = tail;
        }
        if rest
            .first()
            .is_some_and(|&b| CLASS[b as usize] & SPACE != 0)
        {
            rest = match spaces(rest) {
                Ok((r, _)) => r,
                Err(_) => rest,
            };
        }
        let offset = bytes.len() - rest.len();
        let Some(first) = rest.first() else {
            break;
        };
        match first {
            b'(' => {
                if open.len() >= MAX_DEPTH {
                    return Err(ParseError::new(offset, ErrorKind::TooDeep(MAX_DEPTH)));
                }
                open.push(nodes.len() as u32);
                nodes.push(Node {
                    offset: offset as u32,
                    len: 0,
                    end: 0,
                    kind: Kind::List,
                });
                rest = &rest[1..];
            }
            b')' => {
                let Some(start) = open.pop() else {
                    return Err(ParseError::new(offset, ErrorKind::UnexpectedClose));
                };
                let end = nodes.len() as u32;
                if let Some(node) = nodes.get_mut(start as usize) {
                    node.end = end;
                    node.len = offset as u32 + 1 - node.offset;
                }
                rest = &rest[1..];
            }
            b'"' => match quoted(rest) {
                Ok((r, content)) => {
                    push_leaf(&mut nodes, offset + 1, content.len(), Kind::Quoted);
                    rest = r;
                }
                Err(_) => return Err(ParseError::new(offset, ErrorKind::UnclosedString)),
            },
            _ => match atom(rest) {
                Ok((r, content)) => {
                    push_leaf(&mut nodes, offset, content.len(), Kind::Atom);
                    rest = r;
                }
                // `atom` only fails on a delimiter, and every delimiter is handled above.
                Err(_) => return Err(ParseError::new(offset, ErrorKind::UnexpectedClose)),
            },
        }
    }
    if let Some(&outermost) = open.first() {
        let offset = nodes
            .get(outermost as usize)
            .map_or(0, |n| n.offset as usize);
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
