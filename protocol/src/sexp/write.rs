//! Writing s-expressions in SimSpark's layout.

use std::fmt;

use super::Sexp;

/// Whether `text` can be written as a bare atom: non-empty, and free of whitespace,
/// parentheses and `"`.
pub fn is_plain_atom(text: &str) -> bool {
    !text.is_empty()
        && text
            .chars()
            .all(|c| !c.is_whitespace() && c != '\0' && !matches!(c, '(' | ')' | '"'))
}

/// Writes top-level expressions back to back, as SimSpark does (no separator), except that
/// two bare atoms in a row need a space or they would read back as one.
pub fn write_message(out: &mut String, items: &[Sexp]) {
    use std::fmt::Write as _;
    let mut previous_was_atom = false;
    for item in items {
        let is_atom = matches!(item, Sexp::Atom(_));
        if previous_was_atom && is_atom {
            out.push(' ');
        }
        previous_was_atom = is_atom;
        let _ = write!(out, "{item}");
    }
}

impl fmt::Display for Sexp {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Sexp::Atom(text) => f.write_str(text),
            Sexp::Quoted(text) => write!(f, "\"{text}\""),
            Sexp::List(items) => {
                f.write_str("(")?;
                for (i, item) in items.iter().enumerate() {
                    if i > 0 {
                        f.write_str(" ")?;
                    }
                    // Depth is bounded for parsed trees; built trees are the caller's own.
                    write!(f, "{item}")?;
                }
                f.write_str(")")
            }
        }
    }
}
