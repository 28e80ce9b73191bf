//! The client side of SimSpark's protocols: an agent connection on port 3100 that runs the
//! sync loop, and a trainer connection on port 3200 for the training controls.

mod session;
mod trainer;
mod wire;

pub use session::{AgentSession, Handshake};
pub use trainer::TrainerLink;
pub use wire::Wire;

use spark_protocol::ParseError;
use spark_protocol::codec::FrameError;

/// Why a connection failed. Every variant means the episode in flight is lost; the caller
/// decides whether to reconnect.
#[derive(Debug, thiserror::Error)]
pub enum ClientError {
    /// A socket error.
    #[error("socket error: {0}")]
    Io(std::io::Error),
    /// The server did not answer within the deadline.
    #[error("the server did not answer in time")]
    Timeout,
    /// The server closed the connection.
    #[error("the server closed the connection")]
    Closed,
    /// A frame too long or cut short.
    #[error("bad frame: {0}")]
    Frame(FrameError),
    /// A perception that does not parse.
    #[error("malformed perception: {0}")]
    Malformed(ParseError),
    /// A perception that parses but lacks what the agent needs.
    #[error("incomplete perception: {0}")]
    Incomplete(String),
}

impl ClientError {
    fn from_io(e: std::io::Error) -> ClientError {
        match e.kind() {
            std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut => ClientError::Timeout,
            std::io::ErrorKind::ConnectionReset
            | std::io::ErrorKind::ConnectionAborted
            | std::io::ErrorKind::BrokenPipe
            | std::io::ErrorKind::UnexpectedEof => ClientError::Closed,
            _ => ClientError::Io(e),
        }
    }
}
