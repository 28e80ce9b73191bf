//! Error types of the crate.

use thiserror::Error;

/// A BVH file that cannot be read; `line` is 1-based.
#[derive(Debug, Error, PartialEq)]
#[error("line {line}: {kind}")]
pub struct BvhError {
    /// 1-based line number where the problem was found.
    pub line: usize,
    /// What went wrong.
    pub kind: BvhErrorKind,
}

/// What is wrong in a BVH file.
#[derive(Debug, Error, PartialEq)]
pub enum BvhErrorKind {
    /// A keyword other than the one the grammar requires here.
    #[error("expected {expected}, found `{found}`")]
    Expected {
        /// What the grammar wanted.
        expected: &'static str,
        /// What the file has.
        found: String,
    },
    /// The file ends inside the hierarchy or motion section.
    #[error("unexpected end of file, expected {0}")]
    UnexpectedEof(&'static str),
    /// A number that does not parse or is not finite.
    #[error("bad number `{0}`")]
    BadNumber(String),
    /// A channel name that is not one of the six BVH channels.
    #[error("unknown channel `{0}`")]
    UnknownChannel(String),
    /// The file has no joint.
    #[error("no ROOT joint")]
    NoRoot,
    /// Fewer values in the motion section than `Frames:` times channels.
    #[error(
        "motion data ends after {values} values, {expected} expected ({frames} frames of {channels} channels)"
    )]
    ShortMotion {
        /// Values found.
        values: usize,
        /// Values expected.
        expected: usize,
        /// Declared frames.
        frames: usize,
        /// Channels per frame.
        channels: usize,
    },
    /// A frame time that is not positive.
    #[error("frame time must be positive, found {0}")]
    BadFrameTime(f64),
    /// Two joints with the same name.
    #[error("duplicate joint name `{0}`")]
    DuplicateJoint(String),
}

/// Errors of the crate's operations other than BVH reading.
#[derive(Debug, Error)]
pub enum MotionError {
    /// A BVH file could not be read.
    #[error("BVH: {0}")]
    Bvh(#[from] BvhError),
    /// The robot model could not be loaded from spark-rsg.
    #[error("robot model: {0}")]
    Robot(String),
    /// A joint map is incomplete or names joints the skeleton does not have.
    #[error("joint map: {0}")]
    JointMap(String),
    /// The skeleton's limbs could not be found from its structure.
    #[error(
        "joint map: {problem}. Chains found: {chains}. Write a map to fill in with --write-map FILE and pass it with --map FILE"
    )]
    Unmappable {
        /// What was missing.
        problem: String,
        /// The chains that were found, `kind: a > b > c`, separated by `; `.
        chains: String,
    },
    /// A TOML joint map that does not parse.
    #[error("joint map TOML: {0}")]
    Toml(#[from] toml::de::Error),
    /// A clip file that does not parse or is inconsistent.
    #[error("clip: {0}")]
    Clip(String),
    /// JSON (de)serialisation failed.
    #[error("JSON: {0}")]
    Json(#[from] serde_json::Error),
    /// A picture could not be drawn or written.
    #[error("render: {0}")]
    Render(String),
    /// An input that the operation cannot use (too few frames, unknown clip kind, ...).
    #[error("{0}")]
    Invalid(String),
    /// File I/O.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The I/O error.
        source: std::io::Error,
    },
}

impl MotionError {
    /// Wraps an I/O error with its path.
    pub fn io(path: impl AsRef<std::path::Path>, source: std::io::Error) -> Self {
        MotionError::Io {
            path: path.as_ref().display().to_string(),
            source,
        }
    }
}
