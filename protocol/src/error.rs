//! The one error type every parser in this crate returns.

use std::fmt;

/// What was wrong with a message, and where.
///
/// `offset` is the byte offset into the payload (the frame without its length prefix) at which
/// the problem starts, so a log line can point at it.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{kind} at byte {offset}")]
pub struct ParseError {
    /// Byte offset into the message where the problem starts.
    pub offset: usize,
    /// What the problem is.
    pub kind: ErrorKind,
}

impl ParseError {
    /// Builds an error at `offset`.
    pub fn new(offset: usize, kind: ErrorKind) -> Self {
        Self { offset, kind }
    }
}

/// The kinds of [`ParseError`].
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum ErrorKind {
    /// The bytes are not UTF-8 (SimSpark's messages are ASCII).
    #[error("input is not valid UTF-8")]
    InvalidUtf8,
    /// A `)` with no `(` to close.
    #[error("')' closes nothing")]
    UnexpectedClose,
    /// A `(` that is never closed.
    #[error("'(' is never closed")]
    Unclosed,
    /// A `"` that is never closed.
    #[error("quoted string is never closed")]
    UnclosedString,
    /// Lists nested deeper than the parser allows.
    #[error("lists nested deeper than {0} levels")]
    TooDeep(usize),
    /// The message is longer than the parser can index (4 GiB).
    #[error("message longer than 4 GiB")]
    TooLong,
    /// Something other than what the grammar needs here.
    #[error("expected {expected}, found {found}")]
    Expected {
        /// What the grammar needs at this point.
        expected: &'static str,
        /// What is there instead (shortened to at most 40 characters).
        found: Found,
    },
    /// A required part is missing.
    #[error("missing {0}")]
    Missing(&'static str),
    /// A predicate or keyword this message type does not know.
    #[error("unknown {what} `{name}`")]
    Unknown {
        /// What kind of name it is (effector, perceptor, command, ...).
        what: &'static str,
        /// The name (shortened to at most 40 characters).
        name: Found,
    },
    /// A number that is NaN or infinite (or overflows) where only finite values make sense.
    #[error("{what} must be a finite number, found {value}")]
    NotFinite {
        /// Which value.
        what: &'static str,
        /// The value as written (shortened).
        value: Found,
    },
    /// A value that parses but is out of its allowed range.
    #[error("{what} out of range: {value}")]
    OutOfRange {
        /// Which value.
        what: &'static str,
        /// The value as written (shortened).
        value: Found,
    },
}

/// A piece of the input quoted in an error, shortened so errors stay small whatever the input.
#[derive(Clone, PartialEq, Eq)]
pub struct Found(String);

impl Found {
    /// The longest piece of input an error quotes, in characters.
    pub const MAX_CHARS: usize = 40;

    /// Quotes `text`, cutting it after [`Found::MAX_CHARS`] characters.
    pub fn new(text: &str) -> Self {
        match text.char_indices().nth(Self::MAX_CHARS) {
            Some((cut, _)) => Found(format!("{}...", &text[..cut])),
            None => Found(text.to_owned()),
        }
    }

    /// The quoted text.
    pub fn as_str(&self) -> &str {
        &self.0
    }
}

impl fmt::Display for Found {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "`{}`", self.0)
    }
}

impl fmt::Debug for Found {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Debug::fmt(&self.0, f)
    }
}
