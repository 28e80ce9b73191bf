//! Typed errors of loading and evaluating scene files.

use std::fmt;

use serde::Serialize;
use thiserror::Error;

use crate::eval::ExprError;
use crate::syntax::ParseError;

/// A place in a scene file.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct Location {
    /// File name as resolved (a path, or `builtin:rsg/...` for the crate's own files).
    pub file: String,
    /// 1-based line.
    pub line: u32,
    /// 1-based column.
    pub column: u32,
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}:{}", self.file, self.line, self.column)
    }
}

/// Renders an optional importer location for messages.
fn from_where(at: &Option<Location>) -> String {
    match at {
        Some(l) => format!(" (imported at {l})"),
        None => String::new(),
    }
}

/// Everything that can go wrong while loading a scene.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum RsgError {
    /// The file could not be parsed.
    #[error(transparent)]
    Parse(#[from] ParseError),
    /// A scene name that no search folder contains.
    #[error("scene file '{name}' not found in the search path{}", from_where(.imported_at))]
    FileNotFound {
        /// The name as written.
        name: String,
        /// The `importScene` call, if any.
        imported_at: Option<Location>,
    },
    /// The file exists but could not be read.
    #[error("cannot read '{path}': {message}{}", from_where(.imported_at))]
    Io {
        /// The path tried.
        path: String,
        /// The operating-system message.
        message: String,
        /// The `importScene` call, if any.
        imported_at: Option<Location>,
    },
    /// `$name` is not defined in the current file's scope.
    #[error("{at}: unknown variable '{name}'")]
    UnknownVariable {
        /// The variable including `$`.
        name: String,
        /// Where it was used.
        at: Location,
    },
    /// A template was imported with the wrong number of arguments.
    #[error("{at}: template ({}) takes {} argument(s) but {given} were given", .params.join(" "), .params.len())]
    TemplateArity {
        /// The template's parameter names.
        params: Vec<String>,
        /// How many were passed.
        given: usize,
        /// The `templ` statement.
        at: Location,
    },
    /// `switch` found no case equal to the value.
    #[error("{at}: switch has no case '{value}'")]
    NoMatchingCase {
        /// The value switched on.
        value: String,
        /// The `switch` statement.
        at: Location,
    },
    /// An `eval` expression failed.
    #[error("{at}: cannot evaluate '{expr}': {source}")]
    Expression {
        /// The expression text after substitution.
        expr: String,
        /// The reason.
        source: ExprError,
        /// The `eval` list.
        at: Location,
    },
    /// A statement of the wrong shape (e.g. `(nd)` without a class).
    #[error("{at}: {message}")]
    BadStatement {
        /// What is wrong.
        message: String,
        /// The statement.
        at: Location,
    },
    /// A Transform method (run immediately) got arguments it cannot use.
    #[error("{at}: bad arguments for {method}: {message}")]
    BadArgument {
        /// The method.
        method: String,
        /// What is wrong.
        message: String,
        /// The call.
        at: Location,
    },
    /// `sel` named a child that does not exist.
    #[error("{at}: no child named '{name}' to select")]
    NoSuchChild {
        /// The name.
        name: String,
        /// The statement.
        at: Location,
    },
    /// Imports nest too deeply (probably a file importing itself).
    #[error("{at}: imports nest deeper than {max} levels while importing '{name}'")]
    ImportTooDeep {
        /// The file being imported.
        name: String,
        /// The limit.
        max: usize,
        /// The `importScene` call.
        at: Location,
    },
}

impl RsgError {
    /// The location the error points at, if it has one (`file`, `line`, `column`).
    pub fn location(&self) -> Option<Location> {
        match self {
            RsgError::Parse(e) => Some(Location {
                file: e.file.clone(),
                line: e.line,
                column: e.column,
            }),
            RsgError::FileNotFound { imported_at, .. } | RsgError::Io { imported_at, .. } => {
                imported_at.clone()
            }
            RsgError::UnknownVariable { at, .. }
            | RsgError::TemplateArity { at, .. }
            | RsgError::NoMatchingCase { at, .. }
            | RsgError::Expression { at, .. }
            | RsgError::BadStatement { at, .. }
            | RsgError::BadArgument { at, .. }
            | RsgError::NoSuchChild { at, .. }
            | RsgError::ImportTooDeep { at, .. } => Some(at.clone()),
        }
    }
}
