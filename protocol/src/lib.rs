//! # spark-protocol
//!
//! The languages SimSpark (rcssserver3d) speaks on its two TCP ports, for Spark-RS's server and
//! agent and for anyone writing a client:
//!
//! - [`sexp`]: s-expressions, parsed in one byte-class driven pass into a flat borrowed tape,
//!   written back in SimSpark's exact layout;
//! - [`codec`]: the 4-byte big-endian length framing as a tokio-util `Decoder`/`Encoder`;
//! - [`number`]: SimSpark's number formats (`%.2f` for agents, `%g` for monitors) and strict
//!   number parsing;
//! - typed messages in both directions: [`agent`] (perceptions and effector commands, port
//!   3100), [`monitor`] (the scene stream, port 3200) and [`trainer`] (commands a monitor sends);
//! - [`startup`]: the line `spark-server` prints once it listens, which launchers read.
//!
//! Every parser returns a [`ParseError`] naming what was wrong and the byte offset; nothing in
//! this crate panics on input.

pub mod agent;
pub mod codec;
pub mod decode;
pub mod error;
pub mod monitor;
pub mod number;
pub mod play_mode;
pub mod sexp;
pub mod startup;
pub mod trainer;

pub use codec::{FrameCodec, FrameError};
pub use error::{ErrorKind, Found, ParseError};
pub use play_mode::PlayMode;
pub use sexp::{Document, Expr, Items, Sexp};
