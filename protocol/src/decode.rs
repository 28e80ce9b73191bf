//! Small helpers shared by the typed decoders: reading numbers, atoms and named sub-lists out
//! of an [`Expr`], each failure a located [`ParseError`].
//!
//! Number policy for perceptions and trainer commands (SimSpark uses C's `atof`, which reads
//! garbage as 0): every numeric field is read strictly with [`parse_f64`]; a field that is not
//! a decimal number is an error naming the field, and NaN or infinity cannot be written in
//! that grammar at all. Integer fields accept an integral decimal (`7` or `7.0`) and refuse
//! `3.7`. Agent commands are read as SimSpark reads them instead (`agent::lenient`).

use crate::error::{ErrorKind, Found, ParseError};
use crate::number::parse_f64;
use crate::sexp::{Expr, Items};

/// Reads a finite number.
pub fn number(e: Expr<'_, '_>, what: &'static str) -> Result<f64, ParseError> {
    match e.atom() {
        Some(text) => parse_f64(text).ok_or_else(|| {
            let lower = text.to_ascii_lowercase();
            let unsigned = lower.trim_start_matches(['+', '-']);
            let overflows = text.parse::<f64>().is_ok_and(|v| v.is_infinite());
            if matches!(unsigned, "nan" | "inf" | "infinity") || overflows {
                e.error(ErrorKind::NotFinite {
                    what,
                    value: Found::new(text),
                })
            } else {
                e.expected(what)
            }
        }),
        None => Err(e.expected(what)),
    }
}

/// Reads an integral number (`7`, `7.0`; not `7.5`).
pub fn integer(e: Expr<'_, '_>, what: &'static str) -> Result<i64, ParseError> {
    let value = number(e, what)?;
    if value.fract() != 0.0 || value.abs() > 9.0e15 {
        return Err(e.error(ErrorKind::OutOfRange {
            what,
            value: Found::new(e.text()),
        }));
    }
    Ok(value as i64)
}

/// Reads a bare atom (a quoted string is refused: written back as an atom it would change).
pub fn atom<'a>(e: Expr<'_, 'a>, what: &'static str) -> Result<&'a str, ParseError> {
    e.atom().ok_or_else(|| e.expected(what))
}

/// Takes the next item of `items`, or fails with "missing `what`" at `at`.
pub fn next<'d, 'a>(
    items: &mut Items<'d, 'a>,
    at: Expr<'d, 'a>,
    what: &'static str,
) -> Result<Expr<'d, 'a>, ParseError> {
    items
        .next()
        .ok_or_else(|| ParseError::new(end_offset(at), ErrorKind::Missing(what)))
}

/// Fails if `items` has anything left.
pub fn finish(items: &mut Items<'_, '_>, what: &'static str) -> Result<(), ParseError> {
    match items.next() {
        Some(extra) => Err(extra.error(ErrorKind::Expected {
            expected: what,
            found: Found::new(extra.text()),
        })),
        None => Ok(()),
    }
}

/// Reads exactly `N` numbers from the arguments of a list like `(rt 1 2 3)`.
pub fn numbers<const N: usize>(
    list: Expr<'_, '_>,
    what: &'static str,
) -> Result<[f64; N], ParseError> {
    let mut out = [0.0; N];
    let mut args = list.args();
    for slot in &mut out {
        *slot = number(next(&mut args, list, what)?, what)?;
    }
    finish(&mut args, "end of list")?;
    Ok(out)
}

/// The single argument of `list`, as in `(time 12.3)`.
pub fn single<'d, 'a>(list: Expr<'d, 'a>, what: &'static str) -> Result<Expr<'d, 'a>, ParseError> {
    let mut args = list.args();
    let value = next(&mut args, list, what)?;
    finish(&mut args, "end of list")?;
    Ok(value)
}

/// The first sub-list of `list` whose head is `name`, as in `(init (unum 1)(teamname A))`.
pub fn field<'d, 'a>(list: Expr<'d, 'a>, name: &str) -> Option<Expr<'d, 'a>> {
    list.args().find(|e| e.head() == Some(name))
}

/// The single argument of the sub-list `(name VALUE)` of `list`.
pub fn field_value<'d, 'a>(
    list: Expr<'d, 'a>,
    name: &str,
    what: &'static str,
) -> Result<Option<Expr<'d, 'a>>, ParseError> {
    match field(list, name) {
        None => Ok(None),
        Some(sub) => single(sub, what).map(Some),
    }
}

/// Offset just inside the closing parenthesis of a list (where a missing item would go).
fn end_offset(e: Expr<'_, '_>) -> usize {
    e.offset() + e.text().len().saturating_sub(1)
}
