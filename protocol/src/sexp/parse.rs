//! The s-expression parser: nom for the tokens, an explicit stack for the nesting.
//!
//! Nesting is tracked on a heap stack rather than by recursion so that no input, however deep,
//! can overflow the thread's stack; depth is still capped ([`MAX_DEPTH`]) because nothing
//! SimSpark speaks goes past a handful of levels.

use nom::IResult;
use nom::Parser;
use nom::bytes::complete::{escaped, take_till1, take_while};
use nom::character::complete::{anychar, char, none_of};
use nom::combinator::{opt, recognize};
use nom::sequence::delimited;

use super::{Document, Kind, Node};
use crate::error::{ErrorKind, ParseError};

/// The deepest nesting of lists the parser accepts.
pub const MAX_DEPTH: usize = 64;

/// SimSpark's separators. NUL counts too: SimSpark terminates messages with it internally and
/// some old agents send one, so it must not end up inside an atom.
fn is_space(c: char) -> bool {
    matches!(c, ' ' | '\t' | '\n' | '\r' | '\x0b' | '\x0c' | '\0')
}

fn is_delimiter(c: char) -> bool {
    is_space(c) || matches!(c, '(' | ')' | '"')
}

fn spaces(input: &str) -> IResult<&str, &str> {
    take_while(is_space)(input)
}

fn atom(input: &str) -> IResult<&str, &str> {
    take_till1(is_delimiter)(input)
}

/// A double-quoted string; a backslash escapes the next character. Returns the raw contents.
fn quoted(input: &str) -> IResult<&str, &str> {
    delimited(
        char('"'),
        recognize(opt(escaped(none_of("\\\""), '\\', anychar))),
        char('"'),
    )
    .parse(input)
}

/// Parses a whole message: any number of top-level expressions.
pub fn parse_document(src: &str) -> Result<Document<'_>, ParseError> {
    if u32::try_from(src.len()).is_err() {
        return Err(ParseError::new(0, ErrorKind::TooLong));
    }
    // About one node per six bytes in a perception; one allocation in the common case.
    let mut nodes: Vec<Node<'_>> = Vec::with_capacity(src.len() / 6 + 4);
    let mut open: Vec<u32> = Vec::new();
    let mut rest = src;
    loop {
        rest = match spaces(rest) {
            Ok((r, _)) => r,
            Err(_) => rest,
        };
        let offset = src.len() - rest.len();
        let Some(first) = rest.as_bytes().first() else {
            break;
        };
        match first {
            b'(' => {
                if open.len() >= MAX_DEPTH {
                    return Err(ParseError::new(offset, ErrorKind::TooDeep(MAX_DEPTH)));
                }
                open.push(nodes.len() as u32);
                nodes.push(Node {
                    text: "",
                    offset: offset as u32,
                    kind: Kind::List,
                    end: 0,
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
                    node.text = src.get(node.offset as usize..=offset).unwrap_or("");
                }
                rest = &rest[1..];
            }
            b'"' => match quoted(rest) {
                Ok((r, text)) => {
                    push_leaf(&mut nodes, text, offset, Kind::Quoted);
                    rest = r;
                }
                Err(_) => return Err(ParseError::new(offset, ErrorKind::UnclosedString)),
            },
            _ => match atom(rest) {
                Ok((r, text)) => {
                    push_leaf(&mut nodes, text, offset, Kind::Atom);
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

fn push_leaf<'a>(nodes: &mut Vec<Node<'a>>, text: &'a str, offset: usize, kind: Kind) {
    let end = nodes.len() as u32 + 1;
    nodes.push(Node {
        text,
        offset: offset as u32,
        kind,
        end,
    });
}
