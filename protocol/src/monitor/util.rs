//! Private decoding and writing helpers for the monitor stream.
//!
//! These sit here rather than in `decode.rs` (shared with other modules being written in
//! parallel): the monitor needs a number reader whose NaN/infinity error names the field, a
//! bare-atom reader that refuses quoted strings (the writer would drop the quotes), and `%g`
//! writers for runs of numbers.

use crate::decode;
use crate::error::{ErrorKind, Found, ParseError};
use crate::number::{parse_f64, write_g6, write_i64};
use crate::sexp::{Expr, Items};

/// Reads a finite number; `nan`/`inf` and garbage are both "expected `what`", so the error
/// names the field. The finiteness check is needed on top of `parse_f64`'s grammar: a
/// decimal too large for an `f64` (`1e999`) parses to infinity.
pub(crate) fn number(e: Expr<'_, '_>, what: &'static str) -> Result<f64, ParseError> {
    e.atom()
        .filter(|_| !e.is_quoted())
        .and_then(parse_f64)
        .filter(|v| v.is_finite())
        .ok_or_else(|| e.expected(what))
}

/// Reads an integral number that fits `i64` (`7`, not `7.5`).
pub(crate) fn integer(e: Expr<'_, '_>, what: &'static str) -> Result<i64, ParseError> {
    let value = number(e, what)?;
    if value.fract() != 0.0 || value.abs() > 9.0e15 {
        return Err(e.error(ErrorKind::OutOfRange {
            what,
            value: Found::new(e.text()),
        }));
    }
    Ok(value as i64)
}

/// Reads a bare (unquoted) atom.
pub(crate) fn bare<'a>(e: Expr<'_, 'a>, what: &'static str) -> Result<&'a str, ParseError> {
    match e.atom() {
        Some(text) if !e.is_quoted() => Ok(text),
        _ => Err(e.expected(what)),
    }
}

/// Reads `0` or `1` (how a C++ stream prints a `bool`).
pub(crate) fn flag(e: Expr<'_, '_>, what: &'static str) -> Result<bool, ParseError> {
    match e.atom() {
        Some("1") if !e.is_quoted() => Ok(true),
        Some("0") if !e.is_quoted() => Ok(false),
        _ => Err(e.expected(what)),
    }
}

/// Reads exactly `N` numbers from the arguments of `list`, then the end of the list.
pub(crate) fn numbers<const N: usize>(
    list: Expr<'_, '_>,
    what: &'static str,
) -> Result<[f64; N], ParseError> {
    let mut out = [0.0; N];
    let mut args = list.args();
    for slot in &mut out {
        *slot = number(decode::next(&mut args, list, what)?, what)?;
    }
    decode::finish(&mut args, "end of list")?;
    Ok(out)
}

/// Reads the single argument of `list`.
pub(crate) fn single<'d, 'a>(
    list: Expr<'d, 'a>,
    what: &'static str,
) -> Result<Expr<'d, 'a>, ParseError> {
    let mut args = list.args();
    let value = decode::next(&mut args, list, what)?;
    decode::finish(&mut args, "end of list")?;
    Ok(value)
}

/// Fails unless `list` has no arguments.
pub(crate) fn no_args(list: Expr<'_, '_>) -> Result<(), ParseError> {
    decode::finish(&mut list.args(), "end of list")
}

/// Takes the next item if it is a list headed `name`.
pub(crate) fn take_named<'d, 'a>(items: &mut Items<'d, 'a>, name: &str) -> Option<Expr<'d, 'a>> {
    let mut probe = items.clone();
    match probe.next() {
        Some(e) if e.head() == Some(name) => {
            *items = probe;
            Some(e)
        }
        _ => None,
    }
}

/// Takes the next item, which must be a list headed `name`.
pub(crate) fn expect_named<'d, 'a>(
    items: &mut Items<'d, 'a>,
    at: Expr<'d, 'a>,
    name: &'static str,
) -> Result<Expr<'d, 'a>, ParseError> {
    let e = decode::next(items, at, name)?;
    if e.head() == Some(name) {
        Ok(e)
    } else {
        Err(e.expected(name))
    }
}

/// Writes ` v0 v1 ...` in `%g`.
pub(crate) fn write_numbers(out: &mut String, values: &[f64]) {
    for &v in values {
        out.push(' ');
        write_g6(out, v);
    }
}

/// Writes `(name v0 v1 ...)` in `%g`.
pub(crate) fn write_list_g6(out: &mut String, name: &str, values: &[f64]) {
    out.push('(');
    out.push_str(name);
    write_numbers(out, values);
    out.push(')');
}

/// Writes `(name n)`.
pub(crate) fn write_list_int(out: &mut String, name: &str, value: i64) {
    out.push('(');
    out.push_str(name);
    out.push(' ');
    write_i64(out, value);
    out.push(')');
}
