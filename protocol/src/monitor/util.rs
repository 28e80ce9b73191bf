//! Private decoding and writing helpers for the monitor stream.
//!
//! The number and atom readers are the shared ones of `decode.rs` (strict, finite, bare atoms
//! only); what is added here is the monitor's own: `0`/`1` flags and `%g` writers for runs of
//! numbers.

use crate::decode;
use crate::error::ParseError;
use crate::number::{write_g6, write_i64};
use crate::sexp::{Expr, Items};

pub(crate) use crate::decode::{atom as bare, integer, number, numbers, single};

/// Reads `0` or `1` (how a C++ stream prints a `bool`).
pub(crate) fn flag(e: Expr<'_, '_>, what: &'static str) -> Result<bool, ParseError> {
    match e.atom() {
        Some("1") if !e.is_quoted() => Ok(true),
        Some("0") if !e.is_quoted() => Ok(false),
        _ => Err(e.expected(what)),
    }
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
