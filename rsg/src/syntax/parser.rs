//! The nom tokenizer and an explicit-stack list builder.
//!
//! Lists are assembled with a stack instead of recursive descent so that
//! adversarial nesting cannot overflow the stack; depth is capped anyway
//! because the evaluator walks the tree recursively.

use nom::{
    IResult, Parser,
    bytes::complete::{tag, take_till, take_while, take_while1},
    character::complete::char,
    sequence::delimited,
};

use super::{Header, Item, ItemKind, MAX_DEPTH, ParseError, ParseErrorKind, Span, SyntaxTree};

/// One lexical token.
#[derive(Debug)]
enum Token<'a> {
    Open,
    Close,
    Atom(&'a str),
    Quoted(&'a str),
    Str(&'a str),
}

/// Maps byte offsets to line and column.
struct Lines<'a> {
    src: &'a str,
    starts: Vec<usize>,
}

impl<'a> Lines<'a> {
    fn new(src: &'a str) -> Self {
        let mut starts = vec![0];
        starts.extend(src.match_indices('\n').map(|(i, _)| i + 1));
        Self { src, starts }
    }

    fn span(&self, offset: usize) -> Span {
        let idx = match self.starts.binary_search(&offset) {
            Ok(i) => i,
            Err(i) => i.saturating_sub(1),
        };
        let start = self.starts.get(idx).copied().unwrap_or(0);
        let column = self
            .src
            .get(start..offset)
            .map(|s| s.chars().count())
            .unwrap_or(0);
        Span {
            line: u32::try_from(idx + 1).unwrap_or(u32::MAX),
            column: u32::try_from(column + 1).unwrap_or(u32::MAX),
            offset,
        }
    }
}

/// Skips whitespace and `;` comments.
fn skip_trivia(mut input: &str) -> &str {
    loop {
        let trimmed = input.trim_start();
        if let Some(rest) = trimmed.strip_prefix(';') {
            let r: IResult<&str, &str> = take_till(|c| c == '\n').parse(rest);
            input = match r {
                Ok((rest, _)) => rest,
                Err(_) => "",
            };
        } else {
            return trimmed;
        }
    }
}

fn is_atom_char(c: char) -> bool {
    !(c.is_whitespace() || c == '(' || c == ')' || c == ';' || c == '"')
}

fn quoted(q: char) -> impl FnMut(&str) -> IResult<&str, &str> {
    move |i| delimited(char(q), take_while(move |c| c != q), char(q)).parse(i)
}

/// Reads one token at the start of `input` (trivia already skipped).
fn token(input: &str) -> IResult<&str, Token<'_>> {
    if let Ok((rest, _)) = tag::<_, _, nom::error::Error<&str>>("(").parse(input) {
        return Ok((rest, Token::Open));
    }
    if let Ok((rest, _)) = tag::<_, _, nom::error::Error<&str>>(")").parse(input) {
        return Ok((rest, Token::Close));
    }
    if input.starts_with('"') {
        let (rest, s) = quoted('"')(input)?;
        return Ok((rest, Token::Str(s)));
    }
    if input.starts_with('\'') {
        let (rest, s) = quoted('\'')(input)?;
        return Ok((rest, Token::Quoted(s)));
    }
    let (rest, s) = take_while1(is_atom_char).parse(input)?;
    Ok((rest, Token::Atom(s)))
}

struct Cursor<'a> {
    src: &'a str,
    rest: &'a str,
    lines: Lines<'a>,
    file: &'a str,
}

impl<'a> Cursor<'a> {
    fn offset(&self) -> usize {
        self.src.len() - self.rest.len()
    }

    fn error_at(&self, offset: usize, kind: ParseErrorKind) -> ParseError {
        let span = self.lines.span(offset);
        ParseError {
            file: self.file.to_string(),
            line: span.line,
            column: span.column,
            kind,
        }
    }

    /// Next token with its start offset, or `None` at end of input.
    fn next(&mut self) -> Result<Option<(usize, Token<'a>)>, ParseError> {
        self.rest = skip_trivia(self.rest);
        if self.rest.is_empty() {
            return Ok(None);
        }
        let at = self.offset();
        match token(self.rest) {
            Ok((rest, tok)) => {
                self.rest = rest;
                Ok(Some((at, tok)))
            }
            Err(_) => {
                let what = if self.rest.starts_with('"') {
                    "closing '\"' of a string"
                } else {
                    "closing quote of a quoted atom"
                };
                Err(self.error_at(
                    at,
                    ParseErrorKind::UnexpectedEnd {
                        expected: what.to_string(),
                    },
                ))
            }
        }
    }

    /// Reads a complete item whose first token is `first` at offset `at`.
    fn item(&mut self, at: usize, first: Token<'a>) -> Result<Item, ParseError> {
        let leaf = |kind| Item {
            kind,
            span: self.lines.span(at),
        };
        match first {
            Token::Atom(s) => return Ok(leaf(ItemKind::Atom(s.to_string()))),
            Token::Quoted(s) => return Ok(leaf(ItemKind::Quoted(s.to_string()))),
            Token::Str(s) => return Ok(leaf(ItemKind::Str(s.to_string()))),
            Token::Close => return Err(self.error_at(at, ParseErrorKind::UnexpectedCloseParen)),
            Token::Open => {}
        }
        // Stack of open lists: (start offset, items so far).
        let mut stack: Vec<(usize, Vec<Item>)> = vec![(at, Vec::new())];
        loop {
            let Some((pos, tok)) = self.next()? else {
                let open = stack.last().map(|(o, _)| *o).unwrap_or(at);
                return Err(self.error_at(open, ParseErrorKind::UnclosedParen));
            };
            let span = self.lines.span(pos);
            let new = match tok {
                Token::Open => {
                    if stack.len() >= MAX_DEPTH {
                        return Err(self.error_at(pos, ParseErrorKind::TooDeep { max: MAX_DEPTH }));
                    }
                    stack.push((pos, Vec::new()));
                    continue;
                }
                Token::Close => {
                    let Some((start, items)) = stack.pop() else {
                        return Err(self.error_at(pos, ParseErrorKind::UnexpectedCloseParen));
                    };
                    let list = Item {
                        kind: ItemKind::List(items),
                        span: self.lines.span(start),
                    };
                    match stack.last_mut() {
                        Some((_, parent)) => {
                            parent.push(list);
                            continue;
                        }
                        None => return Ok(list),
                    }
                }
                Token::Atom(s) => ItemKind::Atom(s.to_string()),
                Token::Quoted(s) => ItemKind::Quoted(s.to_string()),
                Token::Str(s) => ItemKind::Str(s.to_string()),
            };
            if let Some((_, items)) = stack.last_mut() {
                items.push(Item { kind: new, span });
            }
        }
    }
}

fn render(item: &Item) -> String {
    match &item.kind {
        ItemKind::Atom(s) => s.clone(),
        ItemKind::Quoted(s) => format!("'{s}'"),
        ItemKind::Str(s) => format!("\"{s}\""),
        ItemKind::List(v) => {
            let inner: Vec<String> = v.iter().take(4).map(render).collect();
            format!("({})", inner.join(" "))
        }
    }
}

fn check_header(item: &Item) -> Option<Header> {
    let list = item.list()?;
    let [name, major, minor] = list else {
        return None;
    };
    let header = match name.atom()? {
        "RSG" => Header::Rsg,
        "RubySceneGraph" => Header::RubySceneGraph,
        _ => return None,
    };
    (major.atom()? == "0" && minor.atom()? == "1").then_some(header)
}

/// Parses RSG source text, naming it `<input>` in errors.
pub fn parse(src: &str) -> Result<SyntaxTree, ParseError> {
    parse_named("<input>", src)
}

/// Parses RSG source text, naming it `file` in errors.
///
/// Anything after the body list is ignored, as SimSpark does.
pub fn parse_named(file: &str, src: &str) -> Result<SyntaxTree, ParseError> {
    let mut cur = Cursor {
        src,
        rest: src,
        lines: Lines::new(src),
        file,
    };
    let end_err = |cur: &Cursor<'_>, expected: &str| {
        cur.error_at(
            cur.src.len(),
            ParseErrorKind::UnexpectedEnd {
                expected: expected.to_string(),
            },
        )
    };
    let Some((at, tok)) = cur.next()? else {
        return Err(end_err(&cur, "the header (RSG 0 1)"));
    };
    let head = cur.item(at, tok)?;
    let header = check_header(&head).ok_or_else(|| {
        cur.error_at(
            at,
            ParseErrorKind::BadHeader {
                found: render(&head),
            },
        )
    })?;
    let Some((at, tok)) = cur.next()? else {
        return Err(end_err(&cur, "the body list after the header"));
    };
    let body = cur.item(at, tok)?;
    let body_span = body.span;
    match body.kind {
        ItemKind::List(items) => Ok(SyntaxTree {
            file: file.to_string(),
            header,
            body: items,
            body_span,
        }),
        _ => Err(cur.error_at(
            at,
            ParseErrorKind::ExpectedBody {
                found: render(&body),
            },
        )),
    }
}

/// Parses raw bytes, rejecting invalid UTF-8 with the offset of the first bad byte.
pub fn parse_bytes(file: &str, bytes: &[u8]) -> Result<SyntaxTree, ParseError> {
    match std::str::from_utf8(bytes) {
        Ok(src) => parse_named(file, src),
        Err(e) => {
            let offset = e.valid_up_to();
            // The valid prefix is UTF-8, so line and column can be computed on it.
            let prefix = std::str::from_utf8(bytes.get(..offset).unwrap_or(&[])).unwrap_or("");
            let span = Lines::new(prefix).span(offset.min(prefix.len()));
            Err(ParseError {
                file: file.to_string(),
                line: span.line,
                column: span.column,
                kind: ParseErrorKind::InvalidUtf8 { offset },
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_and_items() {
        let t =
            parse("; c\n(RSG 0 1)\n( (nd Foo (load 'a/b.obj') (eval \"X[\"$t\"]\")) )").unwrap();
        assert_eq!(t.header, Header::Rsg);
        assert_eq!(t.body.len(), 1);
        let nd = t.body[0].list().unwrap();
        assert_eq!(nd[0].atom(), Some("nd"));
        assert_eq!(nd[0].span.line, 3);
        assert_eq!(nd[0].span.column, 4);
        let load = nd[2].list().unwrap();
        assert_eq!(load[1].kind, ItemKind::Quoted("a/b.obj".into()));
        let ev = nd[3].list().unwrap();
        assert_eq!(ev[1].kind, ItemKind::Str("X[".into()));
        assert_eq!(ev[2].kind, ItemKind::Atom("$t".into()));
        assert_eq!(ev[3].kind, ItemKind::Str("]".into()));
    }

    #[test]
    fn long_header() {
        assert!(parse("(RubySceneGraph 0 1) ()").is_ok());
        let e = parse("(RSG 0 2) ()").unwrap_err();
        assert!(matches!(e.kind, ParseErrorKind::BadHeader { .. }));
    }

    #[test]
    fn errors_have_positions() {
        let e = parse("(RSG 0 1)\n(\n  (nd X\n)").unwrap_err();
        assert_eq!(e.kind, ParseErrorKind::UnclosedParen);
        assert_eq!((e.line, e.column), (2, 1));
        let e = parse("(RSG 0 1)\n())").unwrap();
        assert!(e.body.is_empty());
        let e = parse("(RSG 0 1)").unwrap_err();
        assert!(matches!(e.kind, ParseErrorKind::UnexpectedEnd { .. }));
        let e = parse("(RSG 0 1) ( \"abc ) ").unwrap_err();
        assert!(matches!(e.kind, ParseErrorKind::UnexpectedEnd { .. }));
        let e = parse_bytes("f.rsg", b"(RSG 0 1)\n(a \xff)").unwrap_err();
        assert_eq!(e.kind, ParseErrorKind::InvalidUtf8 { offset: 13 });
        assert_eq!((e.line, e.column), (2, 4));
        assert!(e.to_string().starts_with("f.rsg:2:4:"));
    }

    #[test]
    fn deep_nesting_is_rejected() {
        let src = format!("(RSG 0 1) {}", "(".repeat(100_000));
        let e = parse(&src).unwrap_err();
        assert!(matches!(e.kind, ParseErrorKind::TooDeep { .. }));
    }
}
