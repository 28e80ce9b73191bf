//! The scene search path: the crate's own files first, then configured folders.

use std::path::{Path, PathBuf};

use crate::models;

/// Where a scene name was found.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Source {
    /// One of the crate's own embedded files.
    Builtin {
        /// Name such as `rsg/agent/nao/nao.rsg`.
        name: &'static str,
        /// The file text.
        text: &'static str,
    },
    /// A file on disk.
    File(PathBuf),
}

impl Source {
    /// The name used in error messages.
    pub fn display_name(&self) -> String {
        match self {
            Source::Builtin { name, .. } => format!("builtin:{name}"),
            Source::File(p) => p.display().to_string(),
        }
    }
}

/// An ordered list of places to look for scene files.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SearchPath {
    builtin: bool,
    dirs: Vec<PathBuf>,
}

impl Default for SearchPath {
    fn default() -> Self {
        Self::new()
    }
}

impl SearchPath {
    /// The crate's own files only.
    pub fn new() -> Self {
        Self {
            builtin: true,
            dirs: Vec::new(),
        }
    }

    /// Only the given folders, without the crate's own files (to load SimSpark's files as they are).
    pub fn dirs_only<I, P>(dirs: I) -> Self
    where
        I: IntoIterator<Item = P>,
        P: Into<PathBuf>,
    {
        Self {
            builtin: false,
            dirs: dirs.into_iter().map(Into::into).collect(),
        }
    }

    /// Adds a folder searched after the builtin files and earlier folders.
    pub fn with_dir(mut self, dir: impl Into<PathBuf>) -> Self {
        self.dirs.push(dir.into());
        self
    }

    /// Adds a folder searched after the builtin files and earlier folders.
    pub fn push_dir(&mut self, dir: impl Into<PathBuf>) {
        self.dirs.push(dir.into());
    }

    /// Whether the crate's own files are searched first.
    pub fn uses_builtin(&self) -> bool {
        self.builtin
    }

    /// The configured folders in search order.
    pub fn dirs(&self) -> &[PathBuf] {
        &self.dirs
    }

    /// Finds `name`: builtin files, then each folder joined with `name`.
    /// An absolute path that exists is used as is.
    pub fn resolve(&self, name: &str) -> Option<Source> {
        if self.builtin
            && let Some((n, text)) = models::builtin(name)
        {
            return Some(Source::Builtin { name: n, text });
        }
        let path = Path::new(name);
        if path.is_absolute() {
            return path.is_file().then(|| Source::File(path.to_path_buf()));
        }
        self.dirs
            .iter()
            .map(|d| d.join(name))
            .find(|p| p.is_file())
            .map(Source::File)
    }
}
